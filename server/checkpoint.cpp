#include "server/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace dynremesh::service {

namespace {

constexpr char kMagic[8] = {'D', 'R', 'M', 'C', 'K', 'P', 'T', '1'};
constexpr std::size_t kHeaderBytes = 8 + 4 + 8 + 8;

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out_ += s;
  }
  void vec3(const Vec3& v) {
    for (int k = 0; k < 3; ++k) pod<double>(v[k]);
  }
  void targets(const EdgeTargets& t) {
    pod(t.eps_min);
    pod(t.eps_max);
    pod<std::uint8_t>(t.from_target_length);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

// Bounds-checked reads; every failure names the field.
class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  template <class T>
  T pod(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  double finite(const char* what) {
    const double d = pod<double>(what);
    if (!std::isfinite(d)) throw CheckpointError(std::string(what) + " is not finite");
    return d;
  }
  // A count of elements of `element_bytes` each, checked against the bytes that remain.
  std::size_t count(std::size_t element_bytes, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (element_bytes && n > (in_.size() - pos_) / element_bytes)
      throw CheckpointError(std::string(what) + ": count " + std::to_string(n) +
                            " exceeds the remaining bytes");
    return static_cast<std::size_t>(n);
  }
  std::string str(const char* what) {
    const std::size_t n = count(1, what);
    std::string s(in_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  Vec3 vec3(const char* what) {
    Vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = finite(what);
    return v;
  }
  EdgeTargets targets(const char* what) {
    EdgeTargets t;
    t.eps_min = finite(what);
    t.eps_max = finite(what);
    t.from_target_length = pod<std::uint8_t>(what) != 0;
    return t;
  }
  bool done() const { return pos_ == in_.size(); }

 private:
  void need(std::size_t n, const char* what) {
    if (in_.size() - pos_ < n)
      throw CheckpointError(std::string("truncated at ") + what + " (offset " +
                            std::to_string(pos_) + ")");
  }
  std::string_view in_;
  std::size_t pos_ = 0;
};

template <class T>
void write_ints(Writer& w, const std::vector<T>& v) {
  w.pod<std::uint64_t>(v.size());
  for (const auto& x : v) w.pod<std::int32_t>(static_cast<std::int32_t>(x));
}

void write_v2(Writer& w, const CheckpointData& c) {
  w.pod<std::uint64_t>(c.skeleton.bone_edges.size());
  for (const auto& [a, b] : c.skeleton.bone_edges) {
    w.pod<std::int32_t>(a);
    w.pod<std::int32_t>(b);
  }
  write_ints(w, c.skeleton.corners);
  w.pod<std::uint64_t>(c.sizing.size());
  for (double x : c.sizing) w.pod(x);
  write_ints(w, c.region.faces);
  w.pod<std::uint8_t>(c.region.center.has_value());
  w.vec3(c.region.center.value_or(Vec3(0, 0, 0)));
  w.pod(c.region.radius);
  w.pod<std::uint8_t>(c.snap_pending);
  w.pod<std::uint64_t>(c.pending_edits.size());
  for (const auto& e : c.pending_edits) {
    w.pod(e.seq);
    w.pod(e.kind);
    w.str(e.request);
  }
  w.pod<std::uint8_t>(c.handle.has_value());
  if (c.handle) {
    write_ints(w, c.handle->roi);
    write_ints(w, c.handle->handle);
    w.pod(c.handle->energy);
    w.pod(c.handle->weights);
    w.pod<std::uint64_t>(c.handle->rest.size());
    for (const auto& p : c.handle->rest) w.vec3(p);
  }
}

void write_payload(Writer& w, const CheckpointData& c) {
  w.str(c.session_id);
  w.str(c.token);
  w.pod(c.state);
  w.pod(c.cap);
  w.pod(c.iteration);
  w.pod(c.pending_steps);
  w.pod<std::uint8_t>(c.run_to_cap);
  w.pod(c.last_seq);
  w.pod(c.applied_seq);
  w.str(c.last_response);
  w.pod(c.mean_edge);
  w.pod(c.area);
  for (float o : c.quant.origin) w.pod(o);
  w.pod(c.quant.range);
  w.pod<std::int32_t>(c.quant.bits);
  w.targets(c.targets);
  w.pod<std::uint8_t>(c.pending_targets.has_value());
  w.targets(c.pending_targets.value_or(EdgeTargets{}));
  w.pod(c.lambda);
  w.pod(c.sliver_angle);
  w.pod(c.convergence_tolerance);
  w.pod(c.weights);
  w.pod(c.max_step_halvings);
  w.pod(c.local_param.projection_cone_degrees);
  w.pod<std::int32_t>(c.local_param.max_faces);
  w.pod<std::uint8_t>(c.local_param.circle_boundary);
  w.pod<std::uint8_t>(c.local_param.circle_on_first_fold);
  w.pod<std::uint64_t>(c.domain_points.size());
  for (const auto& p : c.domain_points) w.vec3(p);
  w.pod<std::uint64_t>(c.domain_faces.size());
  for (const auto& f : c.domain_faces) w.pod(f);
  w.pod<std::uint64_t>(c.faces.size());
  for (const auto& f : c.faces) w.pod(f);
  w.pod<std::uint64_t>(c.link.size());
  for (const auto& lp : c.link) {
    w.pod<std::int32_t>(lp.face);
    w.vec3(lp.bary);
  }
  write_v2(w, c);
  w.pod<std::uint8_t>(c.active_set);  // version 3
  w.pod(c.budget);                    // version 4
  w.pod(c.region_map);                // version 4
}

void check_faces(const std::vector<std::array<std::int32_t, 3>>& faces, std::size_t vertices,
                 const char* what) {
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (auto v : faces[i])
      if (v < 0 || static_cast<std::size_t>(v) >= vertices)
        throw CheckpointError(std::string(what) + " face " + std::to_string(i) +
                              " has vertex index " + std::to_string(v) + " out of range");
}

std::vector<std::int32_t> read_ints(Reader& r, const char* what) {
  std::vector<std::int32_t> v(r.count(4, what));
  for (auto& x : v) x = r.pod<std::int32_t>(what);
  return v;
}

void read_v2(Reader& r, CheckpointData& c) {
  c.skeleton.bone_edges.resize(r.count(8, "skeleton bone edges"));
  for (auto& [a, b] : c.skeleton.bone_edges) {
    a = r.pod<std::int32_t>("skeleton bone edge");
    b = r.pod<std::int32_t>("skeleton bone edge");
  }
  const auto corners = read_ints(r, "skeleton corners");
  c.skeleton.corners.assign(corners.begin(), corners.end());
  c.sizing.resize(r.count(8, "sizing"));
  for (double& x : c.sizing) x = r.finite("sizing value");
  const auto faces = read_ints(r, "region faces");
  c.region.faces.assign(faces.begin(), faces.end());
  const bool ball = r.pod<std::uint8_t>("region") != 0;
  const Vec3 centre = r.vec3("region centre");
  if (ball) c.region.center = centre;
  c.region.radius = r.finite("region radius");
  c.snap_pending = r.pod<std::uint8_t>("snap pending") != 0;
  c.pending_edits.resize(r.count(20, "pending edits"));
  for (auto& e : c.pending_edits) {
    e.seq = r.pod<std::uint64_t>("pending edit seq");
    e.kind = r.pod<std::uint32_t>("pending edit kind");
    e.request = r.str("pending edit");
  }
  if (r.pod<std::uint8_t>("handle") != 0) {
    CheckpointHandle h;
    h.roi = read_ints(r, "handle roi");
    h.handle = read_ints(r, "handle vertices");
    h.energy = r.pod<std::int32_t>("handle energy");
    h.weights = r.pod<std::int32_t>("handle weights");
    h.rest.resize(r.count(24, "handle rest pose"));
    for (auto& p : h.rest) p = r.vec3("handle rest pose");
    c.handle = std::move(h);
  }
}

void read_payload(Reader& r, CheckpointData& c, std::uint32_t version) {
  c.session_id = r.str("session id");
  c.token = r.str("token");
  c.state = r.pod<std::uint32_t>("state");
  c.cap = r.pod<std::uint32_t>("cap");
  c.iteration = r.pod<std::uint32_t>("iteration");
  c.pending_steps = r.pod<std::uint32_t>("pending steps");
  c.run_to_cap = r.pod<std::uint8_t>("run to cap") != 0;
  c.last_seq = r.pod<std::uint64_t>("last seq");
  c.applied_seq = r.pod<std::uint64_t>("applied seq");
  c.last_response = r.str("last response");
  c.mean_edge = r.finite("mean edge");
  c.area = r.finite("area");
  for (float& o : c.quant.origin) o = r.pod<float>("quantization");
  c.quant.range = r.pod<float>("quantization");
  c.quant.bits = r.pod<std::int32_t>("quantization");
  c.targets = r.targets("targets");
  const bool pending = r.pod<std::uint8_t>("pending targets") != 0;
  const EdgeTargets p = r.targets("pending targets");
  if (pending) c.pending_targets = p;
  c.lambda = r.finite("lambda");
  c.sliver_angle = r.finite("sliver angle");
  c.convergence_tolerance = r.finite("convergence tolerance");
  c.weights = r.pod<std::int32_t>("weights");
  c.max_step_halvings = r.pod<std::int32_t>("max step halvings");
  c.local_param.projection_cone_degrees = r.finite("local param");
  c.local_param.max_faces = r.pod<std::int32_t>("local param");
  c.local_param.circle_boundary = r.pod<std::uint8_t>("local param") != 0;
  c.local_param.circle_on_first_fold = r.pod<std::uint8_t>("local param") != 0;
  c.domain_points.resize(r.count(24, "domain points"));
  for (auto& pt : c.domain_points) pt = r.vec3("domain point");
  c.domain_faces.resize(r.count(12, "domain faces"));
  for (auto& f : c.domain_faces) f = r.pod<std::array<std::int32_t, 3>>("domain face");
  c.faces.resize(r.count(12, "faces"));
  for (auto& f : c.faces) f = r.pod<std::array<std::int32_t, 3>>("face");
  c.link.resize(r.count(28, "link"));
  for (auto& lp : c.link) {
    lp.face = r.pod<std::int32_t>("link face");
    lp.bary = r.vec3("link barycentrics");
  }
  if (version >= 2) read_v2(r, c);
  if (version >= 3) c.active_set = r.pod<std::uint8_t>("active set") != 0;
  c.budget = version >= 4 ? r.pod<std::uint32_t>("iteration budget") : c.cap;
  if (version >= 4) c.region_map = r.pod<std::uint8_t>("region map mode");
  if (!r.done()) throw CheckpointError("trailing bytes after the payload");
}

// The version 2 fields: indices in range, sizes matching D. (The skeleton's edges and the region
// are validated again when the engine is built; the pending requests when they are applied.)
void validate_v2(const CheckpointData& c) {
  const auto nv = static_cast<std::int64_t>(c.domain_points.size());
  const auto nf = static_cast<std::int64_t>(c.domain_faces.size());
  auto vertex_ok = [&](std::int64_t v) { return v >= 0 && v < nv; };
  for (const auto& [a, b] : c.skeleton.bone_edges)
    if (!vertex_ok(a) || !vertex_ok(b)) throw CheckpointError("skeleton vertex out of range");
  for (int v : c.skeleton.corners)
    if (!vertex_ok(v)) throw CheckpointError("skeleton corner out of range");
  if (!c.sizing.empty() && c.sizing.size() != c.domain_points.size())
    throw CheckpointError("the sizing field does not have one value per D vertex");
  for (int f : c.region.faces)
    if (f < 0 || f >= nf) throw CheckpointError("region face out of range");
  for (const auto& e : c.pending_edits)
    if (e.kind < 1 || e.kind > 3) throw CheckpointError("bad pending edit kind");
  if (c.handle) {
    for (int v : c.handle->roi)
      if (!vertex_ok(v)) throw CheckpointError("handle roi vertex out of range");
    for (int v : c.handle->handle)
      if (!vertex_ok(v)) throw CheckpointError("handle vertex out of range");
    if (c.handle->energy < 0 || c.handle->energy > 1 || c.handle->weights < 0 ||
        c.handle->weights > 1)
      throw CheckpointError("bad handle fairing options");
    if (c.handle->rest.size() != c.handle->roi.size())
      throw CheckpointError("the handle's rest pose does not match its roi");
  }
}

// Semantic checks: everything the restore relies on is in range.
void validate(const CheckpointData& c) {
  if (c.session_id.empty() || c.session_id.size() > 64 ||
      c.session_id.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw CheckpointError("bad session id");
  if (c.token.empty()) throw CheckpointError("empty token");
  if (c.state < 1 || c.state > 5) throw CheckpointError("bad state " + std::to_string(c.state));
  if (c.quant.bits < 1 || c.quant.bits > 30 || !(c.quant.range > 0))
    throw CheckpointError("bad quantization");
  if (c.weights < 0 || c.weights > 2) throw CheckpointError("bad relaxation weights");
  if (c.domain_faces.empty()) throw CheckpointError("the domain has no faces");
  check_faces(c.domain_faces, c.domain_points.size(), "domain");
  check_faces(c.faces, c.link.size(), "mesh");
  for (std::size_t i = 0; i < c.link.size(); ++i)
    if (c.link[i].face < 0 || static_cast<std::size_t>(c.link[i].face) >= c.domain_faces.size())
      throw CheckpointError("link point " + std::to_string(i) + " names D face " +
                            std::to_string(c.link[i].face) + " out of range");
  validate_v2(c);
}

}  // namespace

std::string encode_checkpoint(const CheckpointData& c) {
  Writer payload;
  write_payload(payload, c);
  const std::string body = payload.take();
  Writer head;
  std::string out(kMagic, sizeof kMagic);
  head.pod(kCheckpointVersion);
  head.pod<std::uint64_t>(body.size());
  head.pod(fnv1a(body));
  out += head.take();
  out += body;
  return out;
}

CheckpointData decode_checkpoint(std::string_view bytes) {
  if (bytes.size() < kHeaderBytes)
    throw CheckpointError("truncated: " + std::to_string(bytes.size()) + " bytes, no header");
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError("not a dynremesh checkpoint (bad magic)");
  Reader head(bytes.substr(sizeof kMagic, kHeaderBytes - sizeof kMagic));
  const auto version = head.pod<std::uint32_t>("version");
  if (version < 1 || version > kCheckpointVersion)
    throw CheckpointError("unsupported version " + std::to_string(version) +
                          " (this server reads 1 to " + std::to_string(kCheckpointVersion) + ")");
  const auto size = head.pod<std::uint64_t>("size");
  const auto hash = head.pod<std::uint64_t>("hash");
  const std::string_view body = bytes.substr(kHeaderBytes);
  if (body.size() != size)
    throw CheckpointError("size mismatch: header says " + std::to_string(size) +
                          " payload bytes, file has " + std::to_string(body.size()));
  if (fnv1a(body) != hash) throw CheckpointError("checksum mismatch (corrupt payload)");
  CheckpointData c;
  Reader r(body);
  read_payload(r, c, version);
  validate(c);
  return c;
}

CheckpointData read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  try {
    return decode_checkpoint(s.str());
  } catch (const CheckpointError& e) {
    throw CheckpointError(path + ": " + e.what());
  }
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  auto fail = [&](const std::string& what) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(what + " " + tmp + ": " + err);
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) fail("cannot create");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      fail("cannot write");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail("cannot flush");
  }
  if (::close(fd) != 0) fail("cannot close");
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename to " + path + ":");
}

}  // namespace dynremesh::service
