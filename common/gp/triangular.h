// L^-1 of a GP's Cholesky factor, stored for prediction batches of a few
// points: the predictive variance needs |L^-1 k_*|^2 for each query's
// kernel column k_*.
//
// Why not Eigen's solveInPlace with L: its blocked TRSM packs blocks of L
// into a buffer on every call. For the batches the filter and the
// controller send (1-16 points) that copy costs more than the solve: at
// N = 1000 the lower triangle is 4 MB per output, read from memory on each
// call, and packing wrote it out again and read it back (gemm_pack_lhs was
// 46 % of BM_PredictBatch/1000/11 in perf). L is fixed once the model is
// conditioned, so it is inverted once, and L^-1 is kept already "packed":
// in strips of kStripRows rows, each strip's entries column by column, so
// that one kStripRows-wide vector of L^-1 multiplies a broadcast entry of
// every query column while the partial sums stay in registers. L^-1 is then
// read once per batch, sequentially, and a batch costs one pass over
// N^2 / 2 doubles. Beyond kMaxRegisterColumns queries the columns are
// taken in groups, each group one more pass.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace rockex::gp {

class PackedLowerInverse {
 public:
  static constexpr int kStripRows = 4;
  static constexpr int kMaxRegisterColumns = 12;

  PackedLowerInverse() = default;
  // From the lower triangle of a non-singular lower-triangular l (N x N).
  // Throws std::invalid_argument when l is not square or not finite.
  explicit PackedLowerInverse(const Eigen::MatrixXd& l);

  Eigen::Index size() const { return n_; }
  std::size_t bytes() const { return packed_.size() * sizeof(double); }  // about N^2 / 2 doubles
  // out(c) = |L^-1 b.col(c)|^2 for the columns of b (N x m, column-major).
  // Throws std::invalid_argument when b has the wrong number of rows.
  void ColumnSquaredNorms(const Eigen::MatrixXd& b, Eigen::VectorXd& out) const;
  // The squared column norms of L^-1, i.e. the diagonal of (L L^T)^-1 (N).
  Eigen::VectorXd InverseGramDiagonal() const;
  // L^-1 b (N x m), for tests and callers that need the vectors themselves.
  Eigen::MatrixXd Apply(const Eigen::MatrixXd& b) const;

 private:
  template <int kCols>
  void Strips(const double* b, Eigen::Index ldb, double* sq, double* v, Eigen::Index ldv) const;
  void Columns(const Eigen::MatrixXd& b, double* sq, double* v, Eigen::Index ldv) const;

  Eigen::Index n_ = 0;
  // Strip s (rows kStripRows*s ...) holds columns 0 .. kStripRows*(s+1)-1,
  // kStripRows entries each (zero above the diagonal and below row N-1).
  std::vector<double> packed_;
};

}  // namespace rockex::gp
