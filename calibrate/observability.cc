#include <grasp/calibrate/observability.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include <grasp/core/io_util.h>

namespace grasp::calibrate {

void ObservabilityOptions::Check() const {
  if (!(null_ratio > 0 && null_ratio < 1)) throw InputError("observability: null_ratio must be in (0, 1)");
  if (!(length_scale_m > 0)) throw InputError("observability: length_scale_m must be positive");
  if (!(max_stddev > 0)) throw InputError("observability: max_stddev must be positive");
}

std::string DescribeNullDirection(const std::vector<std::string>& names, const std::vector<double>& weights) {
  if (names.empty()) return "";
  if (names.size() == 1) return names[0] + " is not observable";
  std::ostringstream os;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) os << (i + 1 == names.size() ? " and " : ", ");
    os << names[i];
  }
  os << " are not separately observable";
  if (names.size() == 2) {
    // Same sign: they move together; opposite: one up, the other down.
    os << (weights[0] * weights[1] > 0 ? " (they move together)" : " (they move in opposite directions)");
  }
  return os.str();
}

InformationAnalysis AnalyseInformation(const Eigen::MatrixXd& jacobian, const std::vector<ParameterName>& names,
                                       const ObservabilityOptions& options) {
  return AnalyseInformationMatrix(jacobian.transpose() * jacobian, names, options);
}

InformationAnalysis AnalyseInformationMatrix(const Eigen::MatrixXd& information,
                                             const std::vector<ParameterName>& names,
                                             const ObservabilityOptions& options) {
  options.Check();
  const int n = static_cast<int>(information.cols());
  if (static_cast<int>(names.size()) != n || information.rows() != n)
    throw std::invalid_argument("AnalyseInformation: one name per column of a square matrix");
  Eigen::VectorXd scale(n);
  for (int i = 0; i < n; ++i) scale[i] = names[i].translation ? options.length_scale_m : 1.0;
  const Eigen::MatrixXd info = scale.asDiagonal() * information * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(info);
  const Eigen::VectorXd ev = es.eigenvalues();  // ascending
  InformationAnalysis out;
  out.observability.eigenvalues.assign(ev.data(), ev.data() + n);
  const double largest = std::max(ev[n - 1], 1e-300);
  std::vector<int> null_idx;
  for (int i = 0; i < n; ++i)
    if (ev[i] < options.null_ratio * largest || ev[i] < 1.0 / (options.max_stddev * options.max_stddev))
      null_idx.push_back(i);
  out.observability.condition = ev[0] > 0 ? largest / ev[0] : INFINITY;
  out.observability.observable = null_idx.empty();
  if (null_idx.empty()) return out;

  // A readable basis of the null space: reduced row echelon form of its basis (as rows), so that each direction
  // involves as few parameters as possible.
  Eigen::MatrixXd basis(null_idx.size(), n);
  for (size_t k = 0; k < null_idx.size(); ++k) basis.row(k) = es.eigenvectors().col(null_idx[k]).transpose();
  int lead_row = 0;
  for (int c = 0; c < n && lead_row < basis.rows(); ++c) {
    int best = lead_row;
    for (int r = lead_row; r < basis.rows(); ++r)
      if (std::abs(basis(r, c)) > std::abs(basis(best, c))) best = r;
    if (std::abs(basis(best, c)) < 1e-6) continue;
    basis.row(lead_row).swap(basis.row(best));
    basis.row(lead_row) /= basis(lead_row, c);
    for (int r = 0; r < basis.rows(); ++r)
      if (r != lead_row) basis.row(r) -= basis(r, c) * basis.row(lead_row);
    ++lead_row;
  }
  for (int r = 0; r < basis.rows(); ++r) {
    Eigen::VectorXd v = basis.row(r).transpose();
    if (v.norm() < 1e-12) continue;
    v.normalize();
    NullDirection d;
    // The parameters involved, in the problem's order (deterministic words whatever the eigen-solver's signs).
    std::vector<std::string> words;
    for (int i = 0; i < n; ++i) {
      if (std::abs(v[i]) < 0.15) continue;
      d.parameters.push_back(i);
      d.weights.push_back(v[i]);
      words.push_back(names[i].words);
    }
    d.words = DescribeNullDirection(words, d.weights);
    out.observability.unobservable.push_back(d.words);
    out.null_directions.push_back(d);
  }
  return out;
}

}  // namespace grasp::calibrate
