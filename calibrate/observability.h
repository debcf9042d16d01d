// Which parameters a calibration's data determines: the information matrix J^T J at the solution, its null space,
// and that null space said in words ("camera z in the base and marker z on the flange are not separately
// observable: they move together").
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include <grasp/calibrate/calibration_io.h>

namespace grasp::calibrate {

struct ObservabilityOptions {
  // An eigenvalue of the scaled information matrix below `null_ratio` times the largest is a null direction.
  double null_ratio = 1e-9;
  // Translation tangent coordinates are scaled by this length (metres) before the eigen-decomposition, so that a
  // rotation of 1 rad and a translation of `length_scale_m` weigh alike.
  double length_scale_m = 0.1;
  // A direction whose standard deviation (1 / sqrt(eigenvalue), residuals in units of their sigma, scaled units)
  // exceeds this is unobservable in practice too: 0.1 is 1 cm along a translation, about 11 degrees of rotation.
  // Noise in the reported poses breaks exact null directions; this keeps them from passing as information.
  double max_stddev = 0.1;
  void Check() const;
};

// A tangent coordinate of the problem: its name in words and whether it is a translation (metres) or a rotation.
struct ParameterName {
  std::string words;  // "camera z in the base", "marker rotation about the flange's x"
  bool translation = false;
};

struct NullDirection {
  std::vector<int> parameters;  // tangent indices involved
  std::vector<double> weights;  // their components (scaled units), same order
  std::string words;
};

struct InformationAnalysis {
  Observability observability;  // observable, unobservable (words), eigenvalues
  std::vector<NullDirection> null_directions;
};

// `jacobian`: residuals x tangent coordinates at the solution (weighted residuals). `names`: one per column.
InformationAnalysis AnalyseInformation(const Eigen::MatrixXd& jacobian, const std::vector<ParameterName>& names,
                                       const ObservabilityOptions& options = {});

// The same from an information matrix (tangent coordinates, unscaled), e.g. one with nuisance parameters
// marginalised out (a Schur complement).
InformationAnalysis AnalyseInformationMatrix(const Eigen::MatrixXd& information,
                                             const std::vector<ParameterName>& names,
                                             const ObservabilityOptions& options = {});

// Words for a null direction, from its components (in the problem's order): "A and B are not separately observable
// (they move together)", "A is not observable", "A, B and C are not separately observable".
std::string DescribeNullDirection(const std::vector<std::string>& names, const std::vector<double>& weights);

}  // namespace grasp::calibrate
