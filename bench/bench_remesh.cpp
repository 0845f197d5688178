// dynremesh_bench: dynremesh's Remesher against CGAL 5.5's isotropic_remeshing, on the shared
// test meshes, in one run and one table.
//
// Every remesher run happens in its own child process (fork + exec of this program in a hidden
// worker mode), so that each side's peak memory (VmHWM of the child, read from /proc/self/status
// right after the remesher returns) holds only that side's own allocations, and so that a crash
// or a hang on one mesh is reported in the table instead of ending the benchmark. The child
// loads the mesh itself, runs one remesher, writes the result mesh to a temporary file (raw
// vertices and triangles, exactly as produced: no validation or repair on the way back) and its
// figures as one JSON line to a pipe. The parent builds the quality report of both results
// against the same original with the same target edge length L.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/version.h>
#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bench/machine_load.h"
#include "core/domain.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/remesher.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace dynremesh::bench {
namespace {

const std::vector<std::string> kMeshes = {
    "fandisk.obj",   "joint.off",  "block.obj",     "bunny.off",  "tweety.off",
    "camelhead.off", "beetle.off", "fertility.off", "kitten.off", "igea.obj"};
// The CAD parts of the feature-preservation section (issue 4), and its feature angle.
const std::vector<std::string> kFeatureMeshes = {"fandisk.obj", "joint.off", "block.obj"};
constexpr double kFeatureAngle = 40.0;

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;

// ---------------------------------------------------------------------------------------------
// Process figures.

// A "VmHWM:" / "VmRSS:" line of /proc/self/status, in MiB (-1 if unreadable).
double proc_status_mib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(key);
  while (std::getline(in, line)) {
    if (line.compare(0, n, key) == 0) {
      return std::strtod(line.c_str() + n, nullptr) / 1024.0;  // the value is in kB
    }
  }
  return -1.0;
}

// User + system CPU seconds of this process so far.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// ---------------------------------------------------------------------------------------------
// Result transfer: raw triangle soup, little-endian, native doubles.
//   "DRMB" u64 nv u64 nf  nv*3 f64  nf*3 i32

void write_raw(const std::string& path, const std::vector<double>& xyz,
               const std::vector<std::int32_t>& tris) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot write the result file");
  const std::uint64_t nv = xyz.size() / 3, nf = tris.size() / 3;
  bool ok = std::fwrite("DRMB", 1, 4, f) == 4 && std::fwrite(&nv, 8, 1, f) == 1 &&
            std::fwrite(&nf, 8, 1, f) == 1 &&
            std::fwrite(xyz.data(), sizeof(double), xyz.size(), f) == xyz.size() &&
            std::fwrite(tris.data(), sizeof(std::int32_t), tris.size(), f) == tris.size();
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) throw std::runtime_error(path + ": short write of the result file");
}

void write_raw(const std::string& path, const Mesh& m) {
  std::vector<double> xyz;
  std::vector<std::int32_t> tris;
  std::vector<std::int32_t> index(m.n_vertices(), -1);
  std::int32_t next = 0;
  for (auto v : m.vertices()) {
    index[v.idx()] = next++;
    const Vec3& p = m.point(v);
    xyz.insert(xyz.end(), {p[0], p[1], p[2]});
  }
  for (auto f : m.faces())
    for (auto v : f.vertices()) tris.push_back(index[v.idx()]);
  write_raw(path, xyz, tris);
}

void write_raw(const std::string& path, const SurfaceMesh& sm) {
  std::vector<double> xyz;
  std::vector<std::int32_t> tris;
  std::vector<std::int32_t> index(sm.number_of_vertices() + sm.number_of_removed_vertices(), -1);
  std::int32_t next = 0;
  for (auto v : sm.vertices()) {
    index[v.idx()] = next++;
    const auto& p = sm.point(v);
    xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
  }
  for (auto f : sm.faces())
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) tris.push_back(index[v.idx()]);
  write_raw(path, xyz, tris);
}

struct RawMesh {
  Mesh mesh;
  std::size_t rejected_faces = 0;  // triangles OpenMesh refused (non-manifold / complex edge)
};

RawMesh read_raw(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4];
  std::uint64_t nv = 0, nf = 0;
  in.read(magic, 4);
  in.read(reinterpret_cast<char*>(&nv), 8);
  in.read(reinterpret_cast<char*>(&nf), 8);
  if (!in || std::memcmp(magic, "DRMB", 4) != 0 || nv > (1ull << 31) || nf > (1ull << 31))
    throw std::runtime_error(path + ": not a result file");
  std::vector<double> xyz(nv * 3);
  std::vector<std::int32_t> tris(nf * 3);
  in.read(reinterpret_cast<char*>(xyz.data()), static_cast<std::streamsize>(xyz.size() * 8));
  in.read(reinterpret_cast<char*>(tris.data()), static_cast<std::streamsize>(tris.size() * 4));
  if (!in) throw std::runtime_error(path + ": truncated result file");
  RawMesh out;
  std::vector<VertexHandle> vh(nv);
  for (std::uint64_t i = 0; i < nv; ++i)
    vh[i] = out.mesh.add_vertex(Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
  for (std::uint64_t f = 0; f < nf; ++f) {
    const std::int32_t a = tris[3 * f], b = tris[3 * f + 1], c = tris[3 * f + 2];
    if (a < 0 || b < 0 || c < 0 || std::uint64_t(a) >= nv || std::uint64_t(b) >= nv ||
        std::uint64_t(c) >= nv)
      throw std::runtime_error(path + ": vertex index out of range");
    if (!out.mesh.add_face(vh[a], vh[b], vh[c]).is_valid()) ++out.rejected_faces;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Worker (child process): one remesher on one mesh.

struct WorkerArgs {
  std::string side, mesh_path, out_path, target_hex;
  int iterations = 5;
  int fd = -1;
  int timeout = 0;
};

void send(int fd, const json& j) {
  const std::string s = j.dump() + "\n";
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t w = ::write(fd, s.data() + done, s.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      return;
    }
    done += static_cast<std::size_t>(w);
  }
}

int worker_main(const WorkerArgs& a) {
  if (a.timeout > 0) alarm(static_cast<unsigned>(a.timeout));
  spdlog::set_level(spdlog::level::warn);
  const double L = std::strtod(a.target_hex.c_str(), nullptr);
  json j;
  try {
    LoadedMesh loaded = load_mesh(a.mesh_path);
    j["rss_after_load_mib"] = proc_status_mib("VmRSS:");
    if (a.side == "ours" || a.side == "ours-features") {
      RemeshParams params;
      params.targets = EdgeTargets::from_length(L);
      // Features off in the main table (the engine targets); detected at the feature angle in
      // the feature section. Detection counts towards the time, as CGAL's does.
      const double c_detect = cpu_seconds();
      const auto t_detect = std::chrono::steady_clock::now();
      if (a.side == "ours-features") params.skeleton = detect_features(loaded.mesh, kFeatureAngle);
      const double detect_cpu = cpu_seconds() - c_detect;
      const double detect_wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_detect).count();
      const double c0 = cpu_seconds();
      const auto t0 = std::chrono::steady_clock::now();
      Remesher r(std::move(loaded.mesh), params);
      Remesher::RunOptions run;
      run.max_iterations = a.iterations;
      const int done = r.run(run);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() +
          detect_wall;
      j["cpu_seconds"] = cpu_seconds() - c0 + detect_cpu;
      j["peak_mib"] = proc_status_mib("VmHWM:");  // before the output copy is made
      j["seconds"] = seconds;
      j["iterations_done"] = done;
      j["converged"] = r.converged();
      const Mesh result = r.result();
      j["faces"] = result.n_faces();
      write_raw(a.out_path, result);
    } else if (a.side == "cgal" || a.side == "cgal-features") {
      SurfaceMesh sm;
      {
        const Mesh& m = loaded.mesh;
        std::vector<SurfaceMesh::Vertex_index> vmap(m.n_vertices());
        for (auto v : m.vertices()) {
          const Vec3& p = m.point(v);
          vmap[v.idx()] = sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
        }
        for (auto f : m.faces()) {
          std::vector<SurfaceMesh::Vertex_index> c;
          for (auto v : f.vertices()) c.push_back(vmap[v.idx()]);
          if (sm.add_face(c) == SurfaceMesh::null_face())
            throw std::runtime_error("CGAL Surface_mesh refused face " + std::to_string(f.idx()));
        }
        loaded.mesh = Mesh();  // CGAL remeshes its own copy; do not carry ours into its peak
      }
      namespace PMP = CGAL::Polygon_mesh_processing;
      const double c0 = cpu_seconds();
      const auto t0 = std::chrono::steady_clock::now();
      if (a.side == "cgal-features") {
        // CGAL's own feature preservation: sharp edges by dihedral angle, constrained, and
        // allowed to relax along themselves.
        auto constrained =
            sm.add_property_map<SurfaceMesh::Edge_index, bool>("e:sharp", false).first;
        PMP::detect_sharp_edges(sm, kFeatureAngle, constrained);
        PMP::isotropic_remeshing(
            faces(sm), L, sm,
            CGAL::parameters::number_of_iterations(static_cast<unsigned>(a.iterations))
                .edge_is_constrained_map(constrained)
                .relax_constraints(true)
                .protect_constraints(false));
      } else {
        PMP::isotropic_remeshing(
            faces(sm), L, sm,
            CGAL::parameters::number_of_iterations(static_cast<unsigned>(a.iterations))
                .protect_constraints(false));
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      j["cpu_seconds"] = cpu_seconds() - c0;
      j["peak_mib"] = proc_status_mib("VmHWM:");
      j["seconds"] = seconds;
      j["iterations_done"] = a.iterations;
      sm.collect_garbage();
      j["faces"] = sm.number_of_faces();
      write_raw(a.out_path, sm);
    } else {
      throw std::runtime_error("unknown worker side " + a.side);
    }
    j["ok"] = true;
    send(a.fd, j);
    return 0;
  } catch (const std::exception& e) {
    j["ok"] = false;
    j["error"] = e.what();
    send(a.fd, j);
    return 3;
  }
}

// ---------------------------------------------------------------------------------------------
// Parent: run a side in a child, collect the figures.

struct SideResult {
  std::string side;
  bool ok = false;
  std::string failure;  // why not ok: the child's error or exit status
  double seconds = 0, cpu_seconds = 0, peak_mib = 0, rss_after_load_mib = 0;
  int iterations_done = 0;
  std::optional<bool> converged;
  std::size_t rejected_faces = 0;
  std::optional<QualityReport> report;
  json child;  // what the child sent
};

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    std::string s = "killed by signal " + std::to_string(sig);
    if (const char* name = sigabbrev_np(sig)) s += std::string(" (SIG") + name + ")";
    if (sig == SIGALRM) s += ", timeout";
    return s;
  }
  return "status " + std::to_string(status);
}

std::string hexfloat(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

SideResult run_side(const std::string& side, const std::string& mesh_path, double L, int iterations,
                    int timeout, const Mesh& original) {
  SideResult r;
  r.side = side;
  char tmpl[] = "/tmp/dynremesh_bench_XXXXXX";
  const int tmpfd = mkstemp(tmpl);
  if (tmpfd < 0) {
    r.failure = std::string("mkstemp: ") + std::strerror(errno);
    return r;
  }
  ::close(tmpfd);
  const std::string out_path = tmpl;

  int p[2];
  if (pipe(p) != 0) {
    r.failure = std::string("pipe: ") + std::strerror(errno);
    std::remove(out_path.c_str());
    return r;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    r.failure = std::string("fork: ") + std::strerror(errno);
    ::close(p[0]);
    ::close(p[1]);
    std::remove(out_path.c_str());
    return r;
  }
  if (pid == 0) {
    ::close(p[0]);
    ::dup2(STDERR_FILENO, STDOUT_FILENO);  // keep the table on stdout clean
    const std::string fd = std::to_string(p[1]), it = std::to_string(iterations),
                      to = std::to_string(timeout), target = hexfloat(L);
    const char* argv[] = {"dynremesh_bench", "--worker",     side.c_str(),     "--worker-mesh",
                          mesh_path.c_str(), "--worker-out", out_path.c_str(), "--worker-target",
                          target.c_str(),    "--worker-fd",  fd.c_str(),       "--iterations",
                          it.c_str(),        "--timeout",    to.c_str(),       nullptr};
    ::execv("/proc/self/exe", const_cast<char* const*>(argv));
    std::perror("execv /proc/self/exe");
    ::_exit(127);
  }
  ::close(p[1]);
  std::string text;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(p[0], buf, sizeof buf);
    if (n > 0) {
      text.append(buf, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  ::close(p[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }

  try {
    if (!text.empty()) r.child = json::parse(text);
  } catch (const std::exception&) {
    r.child = json();
  }
  const bool child_ok = r.child.is_object() && r.child.value("ok", false);
  if (!child_ok || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    r.failure = describe_status(status);
    if (r.child.is_object() && r.child.contains("error"))
      r.failure += ": " + r.child["error"].get<std::string>();
    std::remove(out_path.c_str());
    return r;
  }
  r.seconds = r.child.value("seconds", 0.0);
  r.cpu_seconds = r.child.value("cpu_seconds", 0.0);
  r.peak_mib = r.child.value("peak_mib", 0.0);
  r.rss_after_load_mib = r.child.value("rss_after_load_mib", 0.0);
  r.iterations_done = r.child.value("iterations_done", 0);
  if (r.child.contains("converged")) r.converged = r.child["converged"].get<bool>();
  try {
    RawMesh raw = read_raw(out_path);
    r.rejected_faces = raw.rejected_faces;
    QualityOptions qo;
    qo.feature_angle = kFeatureAngle;
    r.report = quality(original, raw.mesh, L, qo);
    r.ok = true;
  } catch (const std::exception& e) {
    r.failure = std::string("result unreadable / quality failed: ") + e.what();
  }
  std::remove(out_path.c_str());
  return r;
}

// ---------------------------------------------------------------------------------------------
// The table.

constexpr const char* kHeader =
    "mesh           side        faces   time s  peak MiB  min ang  %<30deg  mean Q   min Q  "
    "%val6  Haus %diag   RMS %diag  folds  feat miss%  topo";

void print_rule() { std::printf("%s\n", std::string(std::strlen(kHeader), '-').c_str()); }

void print_row(const std::string& mesh, const std::string& side, const SideResult& r) {
  if (!r.ok) {
    std::printf("%-14s %-6s  FAILED: %s\n", mesh.c_str(), side.c_str(), r.failure.c_str());
    return;
  }
  const QualityReport& q = *r.report;
  const ElementQuality& e = q.result;
  const double d = q.bbox_diagonal > 0 ? q.bbox_diagonal : 1.0;
  std::printf(
      "%-14s %-6s %10zu %8.2f %9.1f %8.2f %8.2f %7.4f %7.4f %6.1f %11.4f %11.5f %6zu %11.3f  %s\n",
      mesh.c_str(), side.c_str(), e.faces, r.seconds, r.peak_mib, e.min_angle,
      e.percent_min_angle_below_30, e.mean_triangle_quality, e.min_triangle_quality,
      e.percent_interior_valence_6, 100.0 * q.hausdorff / d, 100.0 * q.rms / d, q.fold_overs,
      q.feature_fidelity ? q.feature_fidelity->percent_missed : -1.0,
      q.topology_matches ? "yes" : "NO");
}

// The feature samples that lie on the input's own fold-overs (feature_fidelity.h), apart.
void print_fold_split(const std::string& mesh, const std::string& side, const SideResult& r) {
  if (!r.ok || !r.report->feature_fidelity) return;
  const FeatureFidelity& f = *r.report->feature_fidelity;
  std::printf(
      "%-14s %-6s feature samples %zu, missed %zu (%.3f%%); on the input's %zu fold faces %zu, "
      "missed %zu; off them missed %.3f%%\n",
      mesh.c_str(), side.c_str(), f.samples, f.missed, f.percent_missed, f.fold_faces,
      f.fold_samples, f.fold_missed, f.percent_missed_off_folds);
}

void print_input_row(const std::string& mesh, const ElementQuality& e, double L) {
  std::printf("%-14s %-6s %10zu %8s %9s %8.2f %8.2f %7.4f %7.4f %6.1f %11s %11s %6s  L=%.4g\n",
              mesh.c_str(), "input", e.faces, "", "", e.min_angle, e.percent_min_angle_below_30,
              e.mean_triangle_quality, e.min_triangle_quality, e.percent_interior_valence_6, "", "",
              "", L);
}

std::string ratio(double num, double den, int precision = 2) {
  if (!(den > 0) || !std::isfinite(num / den)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*fx", precision, num / den);
  return buf;
}

void print_ratio_row(const std::string& mesh, const SideResult& o, const SideResult& c) {
  if (!o.ok || !c.ok) {
    std::printf("%-14s %-6s  (no ratio: a side failed)\n", mesh.c_str(), "ratio");
    return;
  }
  const QualityReport& qo = *o.report;
  const QualityReport& qc = *c.report;
  std::printf("%-14s %-6s %10s %8s %9s %8s %8s %7s %7s %6s %11s %11s %6s\n", mesh.c_str(), "ratio",
              ratio(double(qo.result.faces), double(qc.result.faces)).c_str(),
              ratio(c.seconds, o.seconds).c_str(), ratio(o.peak_mib, c.peak_mib).c_str(), "", "",
              "", "", "", ratio(qo.hausdorff, qc.hausdorff).c_str(), ratio(qo.rms, qc.rms).c_str(),
              "");
}

// ---------------------------------------------------------------------------------------------
// Targets.

struct Target {
  explicit Target(std::string n, bool only_ours = false)
      : name(std::move(n)), ours_only(only_ours) {}
  std::string name;
  bool ours_only = false;  // comparisons against CGAL
  int ours = 0, cgal = 0, applicable = 0;
  std::vector<std::string> ours_missed;
};

struct MeshOutcome {
  std::string name;
  bool has_boundary = false;
  SideResult ours, cgal;
};

bool meets_angle(const SideResult& r, bool boundary) {
  return r.ok && r.report->result.min_angle >= (boundary ? 20.0 : 30.0);
}

void print_summary(const std::vector<MeshOutcome>& all) {
  std::vector<Target> t = {Target("min angle >= 30 deg (closed) / >= 20 deg (boundary)"),
                           Target("0 fold-overs"),
                           Target("mean Q >= 0.91"),
                           Target(">= 85% interior valence 6"),
                           Target("topology matches the input"),
                           Target("Hausdorff <= CGAL's", true),
                           Target("time >= 2x faster than CGAL", true)};
  auto tally = [](Target& tg, const std::string& mesh, bool ok_side_o, bool ok_side_c, bool o,
                  bool c) {
    ++tg.applicable;
    if (ok_side_o && o) {
      ++tg.ours;
    } else {
      tg.ours_missed.push_back(mesh);
    }
    if (ok_side_c && c) ++tg.cgal;
  };
  for (const MeshOutcome& m : all) {
    const SideResult& o = m.ours;
    const SideResult& c = m.cgal;
    auto fig = [](const SideResult& r, auto f) { return r.ok && f(*r.report); };
    tally(t[0], m.name, o.ok, c.ok, meets_angle(o, m.has_boundary), meets_angle(c, m.has_boundary));
    auto folds = [](const QualityReport& q) { return q.fold_overs == 0; };
    tally(t[1], m.name, o.ok, c.ok, fig(o, folds), fig(c, folds));
    auto meanq = [](const QualityReport& q) { return q.result.mean_triangle_quality >= 0.91; };
    tally(t[2], m.name, o.ok, c.ok, fig(o, meanq), fig(c, meanq));
    auto val6 = [](const QualityReport& q) { return q.result.percent_interior_valence_6 >= 85.0; };
    tally(t[3], m.name, o.ok, c.ok, fig(o, val6), fig(c, val6));
    auto topo = [](const QualityReport& q) { return q.topology_matches; };
    tally(t[4], m.name, o.ok, c.ok, fig(o, topo), fig(c, topo));
    const bool both = o.ok && c.ok;
    tally(t[5], m.name, both, false, both && o.report->hausdorff <= c.report->hausdorff, false);
    tally(t[6], m.name, both, false, both && c.seconds >= 2.0 * o.seconds, false);
  }
  std::printf("\nSummary over %zu meshes: how many meet each target\n", all.size());
  std::printf("  %-54s %7s %7s   %s\n", "target", "ours", "CGAL", "ours misses");
  for (const Target& tg : t) {
    std::string missed;
    for (const std::string& s : tg.ours_missed) missed += (missed.empty() ? "" : " ") + s;
    char ours[16], cgal[16];
    std::snprintf(ours, sizeof ours, "%d/%d", tg.ours, tg.applicable);
    std::snprintf(cgal, sizeof cgal, "%d/%d", tg.cgal, tg.applicable);
    std::printf("  %-54s %7s %7s   %s\n", tg.name.c_str(), ours, tg.ours_only ? "" : cgal,
                missed.empty() ? "-" : missed.c_str());
  }
  double so = 0, sc = 0, co = 0, cc = 0, mo = 0, mc = 0;
  int n = 0;
  for (const MeshOutcome& m : all)
    if (m.ours.ok && m.cgal.ok) {
      so += m.ours.seconds;
      sc += m.cgal.seconds;
      co += m.ours.cpu_seconds;
      cc += m.cgal.cpu_seconds;
      mo = std::max(mo, m.ours.peak_mib);
      mc = std::max(mc, m.cgal.peak_mib);
      ++n;
    }
  if (n > 0)
    std::printf(
        "  total over the %d meshes where both ran: wall ours %.2f s, CGAL %.2f s (CGAL/ours "
        "%s); CPU ours %.2f s, CGAL %.2f s (CGAL/ours %s)\n"
        "  largest peak: ours %.1f MiB, CGAL %.1f MiB\n",
        n, so, sc, ratio(sc, so).c_str(), co, cc, ratio(cc, co).c_str(), mo, mc);
  std::fflush(stdout);
}

json side_json(const SideResult& r) {
  json j;
  j["ok"] = r.ok;
  if (!r.ok) j["failure"] = r.failure;
  j["seconds"] = r.seconds;
  j["cpu_seconds"] = r.cpu_seconds;
  j["peak_mib"] = r.peak_mib;
  j["rss_after_load_mib"] = r.rss_after_load_mib;
  j["iterations_done"] = r.iterations_done;
  if (r.converged) j["converged"] = *r.converged;
  j["faces_rejected_on_transfer"] = r.rejected_faces;
  if (r.report) j["quality"] = r.report->to_json();
  return j;
}

void write_json(const std::string& path, const json& j) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the JSON file");
  out << j.dump(2) << "\n";
}

// The default mesh folder: ../shared/meshes next to the repository root, found from this
// source file's path (as compiled) or from the executable's location, else from the cwd.
std::string default_mesh_dir() {
  std::vector<fs::path> candidates;
  const fs::path src = fs::path(__FILE__);
  if (src.is_absolute())
    candidates.push_back(src.parent_path().parent_path() / ".." / "shared" / "meshes");
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (fs::path d = exe.parent_path(); !d.empty() && d != d.root_path(); d = d.parent_path()) {
      if (fs::exists(d / "core" / "remesher.h", ec)) {
        candidates.push_back(d / ".." / "shared" / "meshes");
        break;
      }
    }
  }
  candidates.push_back(fs::path("..") / "shared" / "meshes");
  for (const fs::path& c : candidates)
    if (fs::is_directory(c, ec)) return fs::weakly_canonical(c, ec).string();
  return (fs::path("..") / "shared" / "meshes").string();
}

// Issue 4's section: both sides with their feature preservation on the CAD parts.
void features_section(const std::string& mesh_dir, const std::vector<std::string>& names,
                      int iterations, int timeout, json& jall) {
  std::vector<std::string> cad;
  for (const auto& n : kFeatureMeshes)
    if (std::find(names.begin(), names.end(), n) != names.end()) cad.push_back(n);
  if (cad.empty()) return;
  std::printf(
      "\nFeatures: ours with the skeleton of edges sharper than %.0f deg (--features auto), CGAL "
      "with detect_sharp_edges(%.0f) + edge_is_constrained_map + relax_constraints; feat miss%% "
      "= feature samples of the input (every 1/1000 diag) farther than 1/1000 diag from a "
      "feature edge of the result\n\n%s\n",
      kFeatureAngle, kFeatureAngle, kHeader);
  print_rule();
  jall["features"] = json::array();
  int fidelity = 0, fidelity_off_folds = 0, angle = 0, folds = 0, haus = 0;
  std::string notes;
  for (const std::string& name : cad) {
    const std::string path = (fs::path(mesh_dir) / name).string();
    Mesh original;
    try {
      original = load_mesh(path).mesh;
    } catch (const std::exception& e) {
      std::printf("%-14s FAILED to load: %s\n", name.c_str(), e.what());
      continue;
    }
    const double L = Domain(original).mean_edge_length();
    const SideResult o = run_side("ours-features", path, L, iterations, timeout, original);
    const SideResult c = run_side("cgal-features", path, L, iterations, timeout, original);
    print_input_row(name, element_quality(original, L), L);
    print_row(name, "ours", o);
    print_row(name, "CGAL", c);
    print_ratio_row(name, o, c);
    print_fold_split(name, "ours", o);
    print_fold_split(name, "CGAL", c);
    print_rule();
    if (o.ok) {
      const auto& q = *o.report;
      fidelity += q.feature_fidelity && q.feature_fidelity->percent_missed <= 0.1;
      fidelity_off_folds +=
          q.feature_fidelity && q.feature_fidelity->percent_missed_off_folds <= 0.1;
      angle += q.result.min_angle >= 20.0;
      folds += q.fold_overs == 0;
      haus += c.ok && q.hausdorff <= c.report->hausdorff;
    }
    jall["features"].push_back({{"name", name}, {"ours", side_json(o)}, {"cgal", side_json(c)}});
  }
  const int n = static_cast<int>(cad.size());
  std::printf(
      "\nFeature targets (ours, of %d): feature samples missed <= 0.1%%: %d; min angle >= 20 "
      "deg: %d (the input's own smaller angles at corners excepted: compare the input rows); "
      "0 fold-overs: %d; Hausdorff <= CGAL with features: %d; missed <= 0.1%% of the samples on "
      "no fold face of the input: %d\n",
      n, fidelity, angle, folds, haus, fidelity_off_folds);
  std::fflush(stdout);
}

int bench_main(const std::string& mesh_dir, const std::vector<std::string>& only, int iterations,
               int timeout, const std::string& json_path) {
  std::vector<std::string> names;
  for (const std::string& n : kMeshes)
    if (only.empty() || std::find(only.begin(), only.end(), n) != only.end()) names.push_back(n);
  for (const std::string& n : only)
    if (std::find(kMeshes.begin(), kMeshes.end(), n) == kMeshes.end()) {
      // Accept the name without extension too.
      bool found = false;
      for (const std::string& k : kMeshes)
        if (fs::path(k).stem() == n) {
          if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
          found = true;
        }
      if (!found) {
        std::fprintf(stderr, "--only: unknown mesh '%s'\n", n.c_str());
        return 2;
      }
    }
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    return std::find(kMeshes.begin(), kMeshes.end(), a) <
           std::find(kMeshes.begin(), kMeshes.end(), b);
  });

  std::printf(
      "dynremesh_bench: dynremesh Remesher vs CGAL %s isotropic_remeshing; %d iterations; "
      "target edge L = 1.0 x mean input edge length\nmeshes: %s\n",
      CGAL_VERSION_STR, iterations, mesh_dir.c_str());
  std::printf(
      "time = wall (steady_clock) of the remesher alone; peak = VmHWM of the side's own child "
      "process (includes loading the input)\n"
      "input rows: the original's element figures and L; ratio rows: faces ours/CGAL, time "
      "CGAL/ours (speed-up), peak ours/CGAL, Hausdorff ours/CGAL, RMS ours/CGAL\n\n");
  std::printf("load average at start: %s; the sides run one after the other, single-threaded\n\n",
              bench::machine_load().c_str());
  std::printf("%s\n", kHeader);
  print_rule();
  std::fflush(stdout);

  json jall;
  jall["cgal_version"] = CGAL_VERSION_STR;
  jall["iterations"] = iterations;
  jall["mesh_dir"] = mesh_dir;
  jall["meshes"] = json::array();
  std::vector<MeshOutcome> outcomes;
  for (const std::string& name : names) {
    const std::string path = (fs::path(mesh_dir) / name).string();
    MeshOutcome m;
    m.name = name;
    Mesh original;
    double L = 0;
    try {
      spdlog::set_level(spdlog::level::warn);
      original = load_mesh(path).mesh;
      L = Domain(original).mean_edge_length();
    } catch (const std::exception& e) {
      std::printf("%-14s FAILED to load: %s\n", name.c_str(), e.what());
      print_rule();
      std::fflush(stdout);
      m.ours.failure = m.cgal.failure = std::string("load failed: ") + e.what();
      jall["meshes"].push_back({{"name", name}, {"error", m.ours.failure}});
      outcomes.push_back(std::move(m));
      continue;
    }
    m.ours = run_side("ours", path, L, iterations, timeout, original);
    m.cgal = run_side("cgal", path, L, iterations, timeout, original);
    const QualityReport* any = m.ours.report   ? &*m.ours.report
                               : m.cgal.report ? &*m.cgal.report
                                               : nullptr;
    const ElementQuality inq = any ? any->original : element_quality(original, L);
    m.has_boundary = any ? any->original_topology.boundary_loops > 0
                         : topology_summary(original).boundary_loops > 0;
    print_input_row(name, inq, L);
    print_row(name, "ours", m.ours);
    print_row(name, "CGAL", m.cgal);
    print_ratio_row(name, m.ours, m.cgal);
    for (const SideResult* r : {&m.ours, &m.cgal})
      if (r->ok && r->rejected_faces > 0)
        std::printf(
            "%-14s %-6s  note: %zu result faces could not be added to an OpenMesh mesh "
            "(non-manifold) and are missing from its figures\n",
            name.c_str(), r->side.c_str(), r->rejected_faces);
    print_rule();
    std::fflush(stdout);

    json jm;
    jm["name"] = name;
    jm["target_edge"] = L;
    jm["input_faces"] = inq.faces;
    jm["has_boundary"] = m.has_boundary;
    jm["ours"] = side_json(m.ours);
    jm["cgal"] = side_json(m.cgal);
    if (m.ours.ok && m.cgal.ok) {
      jm["ratios"] = {
          {"faces_ours_over_cgal", double(m.ours.report->result.faces) /
                                       std::max<double>(1.0, double(m.cgal.report->result.faces))},
          {"time_cgal_over_ours", m.cgal.seconds / std::max(1e-12, m.ours.seconds)},
          {"peak_ours_over_cgal", m.ours.peak_mib / std::max(1e-12, m.cgal.peak_mib)},
          {"hausdorff_ours_over_cgal",
           m.ours.report->hausdorff / std::max(1e-300, m.cgal.report->hausdorff)},
          {"rms_ours_over_cgal", m.ours.report->rms / std::max(1e-300, m.cgal.report->rms)}};
    }
    jall["meshes"].push_back(jm);
    if (!json_path.empty()) write_json(json_path, jall);  // after each mesh: partial runs count
    outcomes.push_back(std::move(m));
  }
  print_summary(outcomes);
  if (!json_path.empty()) write_json(json_path, jall);
  features_section(mesh_dir, names, iterations, timeout, jall);
  if (!json_path.empty()) write_json(json_path, jall);
  return 0;
}

}  // namespace
}  // namespace dynremesh::bench

int main(int argc, char** argv) {
  using namespace dynremesh::bench;
  CLI::App app{
      "dynremesh vs CGAL isotropic_remeshing on the shared test meshes: time, peak memory and "
      "quality in one table"};
  std::string mesh_dir, json_path;
  std::vector<std::string> only;
  int iterations = 5;
  int timeout = 3600;
  WorkerArgs w;
  app.add_option("--meshes", mesh_dir,
                 "Folder with the test meshes (default ../shared/meshes "
                 "next to the repository root)");
  app.add_option("--only", only, "Run only these meshes (comma separated, e.g. bunny.off,kitten)")
      ->delimiter(',');
  app.add_option("--iterations", iterations, "Remeshing iterations on both sides")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--timeout", timeout,
                 "Seconds per side and mesh before the child is killed (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--json", json_path, "Also write all figures (full quality reports) to FILE");
  // The hidden worker mode that each child process runs.
  app.add_option("--worker", w.side)->group("");
  app.add_option("--worker-mesh", w.mesh_path)->group("");
  app.add_option("--worker-out", w.out_path)->group("");
  app.add_option("--worker-target", w.target_hex)->group("");
  app.add_option("--worker-fd", w.fd)->group("");
  CLI11_PARSE(app, argc, argv);

  if (!w.side.empty()) {
    w.iterations = iterations;
    w.timeout = timeout;
    return worker_main(w);
  }
  try {
    return bench_main(mesh_dir.empty() ? default_mesh_dir() : mesh_dir, only, iterations, timeout,
                      json_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dynremesh_bench: %s\n", e.what());
    return 1;
  }
}
