// L^-1 packed in row strips (see triangular.h).
#include "gp/triangular.h"

#include <algorithm>
#include <stdexcept>

#include "gp/cholesky.h"

namespace rockex::gp {

namespace {
constexpr int kR = PackedLowerInverse::kStripRows;
// kR doubles as one vector (AVX2: one ymm register). GCC/Clang vector
// extension: element-wise arithmetic, scalars broadcast.
typedef double Vec __attribute__((vector_size(kR * sizeof(double))));

std::size_t StripOffset(Eigen::Index s) { return static_cast<std::size_t>(kR * kR) * s * (s + 1) / 2; }
}  // namespace

PackedLowerInverse::PackedLowerInverse(const Eigen::MatrixXd& l) : n_(l.rows()) {
  if (l.rows() != l.cols()) throw std::invalid_argument("PackedLowerInverse: matrix is not square");
  Eigen::MatrixXd inv = l.triangularView<Eigen::Lower>();
  if (!inv.allFinite()) throw std::invalid_argument("PackedLowerInverse: matrix is not finite");
  InvertLowerTriangularInPlace(inv);
  const Eigen::Index strips = (n_ + kR - 1) / kR;
  packed_.assign(StripOffset(strips), 0.0);
  for (Eigen::Index s = 0; s < strips; ++s) {
    double* p = packed_.data() + StripOffset(s);
    for (Eigen::Index k = 0; k < kR * (s + 1); ++k) {
      for (int r = 0; r < kR; ++r) {
        const Eigen::Index i = kR * s + r;
        if (i < n_ && k < n_ && k <= i) p[k * kR + r] = inv(i, k);
      }
    }
  }
}

// For kCols query columns at once: every strip's kR rows of L^-1 b in kCols
// vector accumulators, then their squares summed into sq (and, when v is
// not null, the rows stored into v).
template <int kCols>
void PackedLowerInverse::Strips(const double* b, Eigen::Index ldb, double* sq, double* v, Eigen::Index ldv) const {
  const Eigen::Index strips = (n_ + kR - 1) / kR;
  Vec sum[kCols];
  for (int c = 0; c < kCols; ++c) sum[c] = Vec{};
  for (Eigen::Index s = 0; s < strips; ++s) {
    const double* p = packed_.data() + StripOffset(s);
    const Eigen::Index width = std::min<Eigen::Index>(kR * (s + 1), n_);
    Vec acc[kCols];
#pragma GCC unroll 16
    for (int c = 0; c < kCols; ++c) acc[c] = Vec{};
    for (Eigen::Index k = 0; k < width; ++k) {
      Vec col;
      __builtin_memcpy(&col, p + k * kR, sizeof col);
      // Unrolled so that the kCols accumulators live in registers.
#pragma GCC unroll 16
      for (int c = 0; c < kCols; ++c) acc[c] += col * b[c * ldb + k];
    }
#pragma GCC unroll 16
    for (int c = 0; c < kCols; ++c) sum[c] += acc[c] * acc[c];
    if (v != nullptr) {
      const Eigen::Index rows = std::min<Eigen::Index>(kR, n_ - kR * s);
      for (int c = 0; c < kCols; ++c) {
        for (Eigen::Index r = 0; r < rows; ++r) v[c * ldv + kR * s + r] = acc[c][r];
      }
    }
  }
  for (int c = 0; c < kCols; ++c) {
    double t = 0.0;
    for (int r = 0; r < kR; ++r) t += sum[c][r];  // rows past N are zero rows of L^-1
    sq[c] = t;
  }
}

void PackedLowerInverse::Columns(const Eigen::MatrixXd& b, double* sq, double* v, Eigen::Index ldv) const {
  if (b.rows() != n_) throw std::invalid_argument("PackedLowerInverse: right-hand side has the wrong number of rows");
  const Eigen::Index ldb = b.outerStride();
  for (Eigen::Index c0 = 0; c0 < b.cols(); c0 += kMaxRegisterColumns) {
    const Eigen::Index m = std::min<Eigen::Index>(kMaxRegisterColumns, b.cols() - c0);
    const double* bc = b.data() + c0 * ldb;
    double* vc = v != nullptr ? v + c0 * ldv : nullptr;
    switch (m) {
      case 1: Strips<1>(bc, ldb, sq + c0, vc, ldv); break;
      case 2: Strips<2>(bc, ldb, sq + c0, vc, ldv); break;
      case 3: Strips<3>(bc, ldb, sq + c0, vc, ldv); break;
      case 4: Strips<4>(bc, ldb, sq + c0, vc, ldv); break;
      case 5: Strips<5>(bc, ldb, sq + c0, vc, ldv); break;
      case 6: Strips<6>(bc, ldb, sq + c0, vc, ldv); break;
      case 7: Strips<7>(bc, ldb, sq + c0, vc, ldv); break;
      case 8: Strips<8>(bc, ldb, sq + c0, vc, ldv); break;
      case 9: Strips<9>(bc, ldb, sq + c0, vc, ldv); break;
      case 10: Strips<10>(bc, ldb, sq + c0, vc, ldv); break;
      case 11: Strips<11>(bc, ldb, sq + c0, vc, ldv); break;
      default: Strips<12>(bc, ldb, sq + c0, vc, ldv); break;
    }
  }
}

void PackedLowerInverse::ColumnSquaredNorms(const Eigen::MatrixXd& b, Eigen::VectorXd& out) const {
  out.resize(b.cols());
  Columns(b, out.data(), nullptr, 0);
}

Eigen::VectorXd PackedLowerInverse::InverseGramDiagonal() const {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n_);
  const Eigen::Index strips = (n_ + kR - 1) / kR;
  for (Eigen::Index s = 0; s < strips; ++s) {
    const double* p = packed_.data() + StripOffset(s);
    const Eigen::Index width = std::min<Eigen::Index>(kR * (s + 1), n_);
    for (Eigen::Index k = 0; k < width; ++k) {
      for (int r = 0; r < kR; ++r) d[k] += p[k * kR + r] * p[k * kR + r];
    }
  }
  return d;
}

Eigen::MatrixXd PackedLowerInverse::Apply(const Eigen::MatrixXd& b) const {
  Eigen::MatrixXd v(n_, b.cols());
  Eigen::VectorXd sq(b.cols());
  Columns(b, sq.data(), v.data(), v.outerStride());
  return v;
}

}  // namespace rockex::gp
