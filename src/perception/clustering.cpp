#include "perception/clustering.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

namespace rekep::perception {

namespace {

// X = W·F restricted to the mask: the touched grid cells (local numbering) and each pixel's taps into them.
struct MaskOperator {
  RowsD F;                  // G × D features of the touched cells
  std::vector<int> cell;    // N × 4 local cell indices
  std::vector<double> w;    // N × 4 weights
  Eigen::RowVectorXd mean;  // 1 × D mean pixel feature (used when centring)
  bool center = false;

  MaskOperator(const FeatureMap& fm, const std::vector<int>& pixels, bool centre) : center(centre) {
    std::vector<int> local(fm.cells(), -1);
    std::vector<int> touched;
    cell.resize(pixels.size() * 4);
    w.resize(pixels.size() * 4);
    for (std::size_t p = 0; p < pixels.size(); ++p) {
      const FeatureMap::Taps t = fm.taps(pixels[p] % fm.image_width, pixels[p] / fm.image_width);
      for (int i = 0; i < 4; ++i) {
        if (t.weight[i] == 0.0f) {  // not a tap: keeps C = WᵀW free of untouched cells
          cell[p * 4 + i] = 0;
          w[p * 4 + i] = 0.0;
          continue;
        }
        int& l = local[t.cell[i]];
        if (l < 0) {
          l = int(touched.size());
          touched.push_back(t.cell[i]);
        }
        cell[p * 4 + i] = l;
        w[p * 4 + i] = t.weight[i];
      }
    }
    F.resize(Eigen::Index(touched.size()), fm.dim);
    for (std::size_t g = 0; g < touched.size(); ++g)
      F.row(Eigen::Index(g)) = Eigen::Map<const Eigen::RowVectorXf>(fm.cell(touched[g]), fm.dim).cast<double>();
    mean = Eigen::RowVectorXd::Zero(fm.dim);
    if (center) mean = apply_t(RowsD::Ones(Eigen::Index(pixels.size()), 1), false).transpose() / double(pixels.size());
  }
  Eigen::Index n() const { return Eigen::Index(cell.size() / 4); }
  Eigen::Index g() const { return F.rows(); }
  // C = WᵀW (G × G), minus s·sᵀ/N with s = Wᵀ1 when centring: XᵀX = Fᵀ·C·F.
  Eigen::MatrixXd gram_weights() const {
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(g(), g());
    Eigen::VectorXd s = Eigen::VectorXd::Zero(g());
    for (Eigen::Index p = 0; p < n(); ++p)
      for (int i = 0; i < 4; ++i) {
        const double wi = w[p * 4 + i];
        if (wi == 0.0) continue;
        s[cell[p * 4 + i]] += wi;
        for (int j = 0; j < 4; ++j)
          if (const double wj = w[p * 4 + j]; wj != 0.0) C(cell[p * 4 + i], cell[p * 4 + j]) += wi * wj;
      }
    if (center) C -= s * s.transpose() / double(n());
    return C;
  }
  // X·V (N × q), centred when `center`.
  RowsD apply(const Eigen::MatrixXd& V) const {
    const RowsD FV = F * V;
    RowsD Y = RowsD::Zero(n(), V.cols());
    for (Eigen::Index p = 0; p < n(); ++p)
      for (int i = 0; i < 4; ++i)
        if (const double wi = w[p * 4 + i]; wi != 0.0) Y.row(p) += wi * FV.row(cell[p * 4 + i]);
    if (center) Y.rowwise() -= mean * V;
    return Y;
  }
  // Xᵀ·Y (D × q), centred when `centred`.
  Eigen::MatrixXd apply_t(const RowsD& Y, bool centred) const {
    RowsD T = RowsD::Zero(F.rows(), Y.cols());
    for (Eigen::Index p = 0; p < n(); ++p)
      for (int i = 0; i < 4; ++i)
        if (const double wi = w[p * 4 + i]; wi != 0.0) T.row(cell[p * 4 + i]) += wi * Y.row(p);
    Eigen::MatrixXd Z = F.transpose() * T;
    if (centred) Z -= mean.transpose() * Y.colwise().sum();
    return Z;
  }
};

}  // namespace

RowsD pca_project(const FeatureMap& features, const std::vector<int>& pixels, int components, bool center,
                  unsigned seed, int max_iterations) {
  const int D = features.dim;
  if (pixels.empty() || components < 1 || components > D)
    throw std::invalid_argument("pca_project: need pixels and 1 ≤ components ≤ dim (" + std::to_string(D) + "), got " +
                                std::to_string(pixels.size()) + " pixels, " + std::to_string(components) +
                                " components");
  const MaskOperator X(features, pixels, center);
  if (X.g() <= 160 && D > X.g()) {
    // Few grid cells (a patch backbone's mask): exact in cell space. With C = L·Lᵀ (L = Q·Λ^½ from C's
    // eigen-decomposition) the eigenvectors of XᵀX = Fᵀ·C·F are v = Fᵀ·L·u / √λ for the eigenpairs (λ, u) of
    // K = Lᵀ·(F·Fᵀ)·L, a G × G problem instead of D × D.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ec(X.gram_weights());
    const Eigen::MatrixXd L = ec.eigenvectors() * ec.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
    const Eigen::MatrixXd FL = X.F.transpose() * L;  // D × G
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ek(FL.transpose() * FL);
    Eigen::MatrixXd V(D, components);
    for (int c = 0; c < components; ++c) {
      const Eigen::Index i = ek.eigenvalues().size() - 1 - c;
      const double lambda = ek.eigenvalues()[i];
      V.col(c) = lambda > 0 ? (FL * ek.eigenvectors().col(i) / std::sqrt(lambda)).eval() : Eigen::VectorXd::Zero(D);
    }
    return X.apply(V);
  }
  // Small feature spaces: the whole space, exact after one Rayleigh–Ritz step.
  const int q = D <= 32 ? D : std::max(2 * components, components + 4);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd V(D, q);
  for (Eigen::Index i = 0; i < V.size(); ++i) V.data()[i] = normal(rng);
  V = Eigen::HouseholderQR<Eigen::MatrixXd>(V).householderQ() * Eigen::MatrixXd::Identity(D, q);
  for (int it = 0; it < std::max(1, max_iterations); ++it) {
    Eigen::MatrixXd Z = X.apply_t(X.apply(V), center);  // (XᵀX)·V
    // Rayleigh–Ritz in span(V): Ritz vectors sorted by decreasing Ritz value.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(V.transpose() * Z);
    const Eigen::MatrixXd U = es.eigenvectors().rowwise().reverse();
    const Eigen::VectorXd theta = es.eigenvalues().reverse();
    V = V * U;
    Z = Z * U;
    double residual = 0.0;
    for (int c = 0; c < components; ++c) residual = std::max(residual, (Z.col(c) - theta[c] * V.col(c)).norm());
    if (q == D || residual <= 1e-8 * std::max(theta[0], 1e-300)) break;
    V = Eigen::HouseholderQR<Eigen::MatrixXd>(Z).householderQ() * Eigen::MatrixXd::Identity(D, q);
  }
  return X.apply(V.leftCols(components));
}

std::vector<int> cosine_kmeans(const RowsD& input, int k, int max_iterations, unsigned seed, RowsD& centres) {
  const Eigen::Index n = input.rows(), d = input.cols();
  if (k < 1 || n < k) throw std::invalid_argument("cosine_kmeans: need at least k = " + std::to_string(k) + " rows");
  RowsD x = input;
  for (Eigen::Index i = 0; i < n; ++i)
    if (const double len = x.row(i).norm(); len > 0) x.row(i) /= len;
  // k-means++ seeding with the cosine distance 1 − cos.
  std::mt19937 rng(seed);
  centres.resize(k, d);
  centres.row(0) = x.row(std::uniform_int_distribution<Eigen::Index>(0, n - 1)(rng));
  Eigen::VectorXd dist = (1.0 - (x * centres.row(0).transpose()).array()).cwiseMax(0.0).matrix();
  for (int c = 1; c < k; ++c) {
    const double total = dist.sum();
    Eigen::Index pick = 0;
    if (total > 0) {
      double r = std::uniform_real_distribution<double>(0.0, total)(rng);
      while (pick < n - 1 && (r -= dist[pick]) > 0) ++pick;
    } else {
      pick = std::uniform_int_distribution<Eigen::Index>(0, n - 1)(rng);
    }
    centres.row(c) = x.row(pick);
    dist = dist.cwiseMin((1.0 - (x * centres.row(c).transpose()).array()).cwiseMax(0.0).matrix());
  }
  std::vector<int> label(n, -1);
  for (int it = 0; it < std::max(1, max_iterations); ++it) {
    const RowsD sim = x * centres.transpose();
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index best;
      sim.row(i).maxCoeff(&best);
      if (label[i] != int(best)) {
        label[i] = int(best);
        changed = true;
      }
    }
    if (!changed) break;
    RowsD sum = RowsD::Zero(k, d);
    for (Eigen::Index i = 0; i < n; ++i) sum.row(label[i]) += x.row(i);
    for (int c = 0; c < k; ++c)
      if (const double len = sum.row(c).norm(); len > 0) centres.row(c) = sum.row(c) / len;  // empty: keep
  }
  return label;
}

std::vector<Eigen::Vector3d> mean_shift(const std::vector<Eigen::Vector3d>& points, double bandwidth) {
  if (!(bandwidth > 0)) throw std::invalid_argument("mean_shift: bandwidth must be positive");
  if (points.empty()) return {};
  // Bin seeding: one seed per occupied bandwidth-sized bin (its rounded coordinates × bandwidth).
  std::map<std::array<long, 3>, int> bins;
  for (const Eigen::Vector3d& p : points)
    ++bins[{std::lround(p.x() / bandwidth), std::lround(p.y() / bandwidth), std::lround(p.z() / bandwidth)}];
  std::vector<Eigen::Vector3d> seeds;
  if (bins.size() == points.size()) {
    seeds = points;  // sklearn: binning did not reduce the seeds, so every point seeds
  } else {
    for (const auto& [b, count] : bins) seeds.emplace_back(b[0] * bandwidth, b[1] * bandwidth, b[2] * bandwidth);
  }
  struct Mode {
    Eigen::Vector3d centre;
    int count;
  };
  std::vector<Mode> modes;
  const double r2 = bandwidth * bandwidth;
  for (Eigen::Vector3d mean : seeds) {
    int count = 0;
    for (int it = 0; it < 300; ++it) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      count = 0;
      for (const Eigen::Vector3d& p : points)
        if ((p - mean).squaredNorm() <= r2) {
          sum += p;
          ++count;
        }
      if (count == 0) break;
      const Eigen::Vector3d old = mean;
      mean = sum / count;
      if ((mean - old).norm() < 1e-3 * bandwidth) break;
    }
    if (count > 0) modes.push_back({mean, count});
  }
  // Most populated first (ties: larger coordinates first, as sklearn sorts (count, centre) descending).
  std::sort(modes.begin(), modes.end(), [](const Mode& a, const Mode& b) {
    if (a.count != b.count) return a.count > b.count;
    return std::lexicographical_compare(b.centre.data(), b.centre.data() + 3, a.centre.data(), a.centre.data() + 3);
  });
  std::vector<Eigen::Vector3d> kept;
  std::vector<bool> suppressed(modes.size(), false);
  for (std::size_t i = 0; i < modes.size(); ++i) {
    if (suppressed[i]) continue;
    kept.push_back(modes[i].centre);
    for (std::size_t j = i + 1; j < modes.size(); ++j)
      if ((modes[j].centre - modes[i].centre).squaredNorm() <= r2) suppressed[j] = true;
  }
  return kept;
}

}  // namespace rekep::perception
