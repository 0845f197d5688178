// The frames' distance figure (v1::DistanceEstimate): measured on the server after iterations,
// close to the full quality report's Hausdorff distance of the same state.
#ifdef DYNREMESH_HAVE_SERVICE
#include <gtest/gtest.h>

#include <cmath>

#include "core/quality.h"
#include "core/remesher.h"
#include "tests/service_fixture.h"

namespace dynremesh {
namespace {

using client::RemeshClient;
using client::Replica;
using test::kStreamDeadline;
using test::params_rel;
using test::ServerFixture;

TEST_F(ServerFixture, FramesCarryASampledHausdorffCloseToTheFullOne) {
  RemeshClient c = make_client();
  // Coarser than the input (kitten, 5 000 faces), so that M departs from D measurably.
  const auto created = c.create_session(bytes, params_rel(2.5, 5));
  auto stream = c.attach(kStreamDeadline);
  Replica r;
  const auto step = c.step(5);
  const v1::Frame last = read_until(
      *stream, r, [&](const v1::Frame& f) { return settled(f, step.seq()) && f.iteration() == 5; });
  // The last step of a run is always measured, whatever the measuring period.
  ASSERT_TRUE(last.has_distance());
  const v1::DistanceEstimate& d = last.distance();
  EXPECT_EQ(d.iteration(), 5u);
  EXPECT_TRUE(std::isfinite(d.hausdorff_relative()));
  EXPECT_GT(d.hausdorff_relative(), 0.0);  // M is coarser than D: not on it everywhere
  EXPECT_EQ(d.hausdorff_relative(),
            std::max(d.result_to_original_relative(), d.original_to_result_relative()));
  EXPECT_EQ(d.result_samples(), DistanceEstimateOptions{}.result_samples);
  EXPECT_GT(d.original_samples(), 0u);

  // The full report of the same state (no step runs now: the session is finished).
  double full = 0.0;
  ASSERT_TRUE(server->service().inspect(created.session_id(), [&](const Remesher& rm) {
    const QualityReport q = quality(rm.domain().mesh(), rm.mesh(), std::nullopt);
    full = q.hausdorff / q.bbox_diagonal;
  }));
  ASSERT_GT(full, 0.0);
  // A maximum over fewer points: at most a little above the full figure (other sample points),
  // and not far below it on a mesh this size.
  EXPECT_LE(d.hausdorff_relative(), 1.05 * full);
  EXPECT_GE(d.hausdorff_relative(), 0.5 * full);
  RecordProperty("estimate_percent_diag", std::to_string(100 * d.hausdorff_relative()));
  RecordProperty("full_percent_diag", std::to_string(100 * full));
}

TEST_F(ServerFixture, TheKeyframeOfANewSessionCarriesItsDistanceZero) {
  RemeshClient c = make_client();
  c.create_session(bytes, params_rel(2.5, 5));
  auto stream = c.attach(kStreamDeadline);
  v1::Frame first;
  ASSERT_TRUE(stream->read(&first));
  ASSERT_EQ(first.kind(), v1::Frame::KIND_KEYFRAME);
  ASSERT_TRUE(first.has_distance());  // measured, not left for the first iteration
  EXPECT_EQ(first.distance().iteration(), 0u);
  EXPECT_GT(first.distance().original_samples(), 0u);
  // Before any iteration M is D (the identity link): both sides lie on each other.
  EXPECT_LT(first.distance().hausdorff_relative(), 1e-9);
  stream->cancel();
  stream->finish();
}

}  // namespace
}  // namespace dynremesh
#endif
