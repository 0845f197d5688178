#include "core/sparse_cholesky.h"

#include <Eigen/SparseCholesky>
#include <mutex>
#include <optional>

#include "core/errors.h"

#ifdef DYNREMESH_HAVE_CHOLMOD
#include <dlfcn.h>

#include <Eigen/CholmodSupport>
#endif

namespace dynremesh {

namespace {
using Sparse = Eigen::SparseMatrix<double>;

#ifdef DYNREMESH_HAVE_CHOLMOD
// CHOLMOD calls whatever libblas.so.3 the system selects; scripts/install-deps installs Debian's
// serial OpenBLAS. Its threaded build is not usable here: its 60 KB of static TLS is carved from
// every thread's stack and overflows the 100 KB stacks of civetweb's threads (the service's
// metrics exposer crashed). The serial build is not safe for concurrent calls, so every call
// that reaches BLAS (numeric factorization, solve) holds this lock; the assembly, cutting,
// ordering and symbolic analysis of the systems still run concurrently. The reference BLAS
// needs no lock but is about 2x slower on these factors.
std::mutex& blas_lock() {
  static std::mutex m;
  return m;
}

// Debian's CHOLMOD opens an OpenMP team of 4 threads per calling thread only to zero each
// supernode and a map: tiny work, and the teams' spinning cost ~0.6 s CPU of a 2.9 s bunny
// hierarchy. OpenMP regions are made inactive in the calling thread (the OpenMP 5 ICV is per
// thread; this library uses OpenMP nowhere else). A threaded OpenBLAS, should the system pick
// one, is kept to one thread so that a kernel's split (so its rounding) does not depend on the
// core count. Both are looked up at run time, so that any BLAS and OpenMP runtime links.
void single_threaded_kernels() {
  using SetInt = void (*)(int);
  static std::once_flag once;
  std::call_once(once, [] {
    if (auto set = reinterpret_cast<SetInt>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
      set(1);
  });
  static const auto set_levels =
      reinterpret_cast<SetInt>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"));
  thread_local bool done = false;
  if (set_levels && !done) set_levels(0), done = true;
}
#endif
}  // namespace

// Both read only the lower triangle (Eigen::Lower, the default).
struct SparseCholesky::Impl {
  std::optional<Eigen::SimplicialLDLT<Sparse, Eigen::Lower>> ldlt;
#ifdef DYNREMESH_HAVE_CHOLMOD
  std::optional<Eigen::CholmodSupernodalLLT<Sparse, Eigen::Lower>> supernodal;
#endif
};

bool cholesky_solver_available(CholeskySolver solver) {
#ifdef DYNREMESH_HAVE_CHOLMOD
  (void)solver;
  return true;
#else
  return solver != CholeskySolver::CholmodSupernodal;
#endif
}

CholeskySolver resolve_cholesky_solver(CholeskySolver solver) {
  if (solver != CholeskySolver::Default) return solver;
#ifdef DYNREMESH_HAVE_CHOLMOD
  return CholeskySolver::CholmodSupernodal;
#else
  return CholeskySolver::SimplicialLDLT;
#endif
}

SparseCholesky::SparseCholesky(CholeskySolver solver)
    : impl_(std::make_unique<Impl>()),
      requested_(resolve_cholesky_solver(solver)),
      used_(requested_) {
  if (!cholesky_solver_available(requested_))
    throw InputError("this build has no CHOLMOD (libsuitesparse-dev): use SimplicialLDLT");
}

SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

bool SparseCholesky::compute(const Sparse& a) {
  used_ = requested_;
  impl_ = std::make_unique<Impl>();
#ifdef DYNREMESH_HAVE_CHOLMOD
  if (used_ == CholeskySolver::CholmodSupernodal) {
    single_threaded_kernels();
    auto& f = impl_->supernodal.emplace();
    cholmod_common& c = f.cholmod();
    // AMD only: CHOLMOD's default may also try METIS, whose result varied between runs here.
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_AMD;
    c.postorder = 1;
    c.print = 0;          // a failed LL^T is reported by info() and retried below, not printed
    f.analyzePattern(a);  // ordering and symbolic factor: no BLAS, so outside the lock
    if (f.info() == Eigen::Success) {
      const std::lock_guard<std::mutex> lock(blas_lock());
      f.factorize(a);
    }
    if (f.info() == Eigen::Success) return true;
    impl_->supernodal.reset();
    used_ = CholeskySolver::SimplicialLDLT;
  }
#endif
  auto& f = impl_->ldlt.emplace();
  f.compute(a);
  return f.info() == Eigen::Success;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& b) const {
#ifdef DYNREMESH_HAVE_CHOLMOD
  if (impl_->supernodal) {
    const std::lock_guard<std::mutex> lock(blas_lock());
    return impl_->supernodal->solve(b);
  }
#endif
  return impl_->ldlt->solve(b);
}

}  // namespace dynremesh
