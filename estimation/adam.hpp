// Adam (Kingma and Ba 2015), in ascent form, on a fixed-size Eigen block: the fit's steps on
// the inducing pairs and on the log-lengthscales. Its state has the block's fixed maximum size,
// so a step never allocates.
#pragma once

#include "estimation/eigen_config.hpp"

namespace commap::estimation {

template <class Mat>
class Adam {
 public:
  // The paper's defaults for the moment decays and the denominator's floor.
  static constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEpsilon = 1e-8;

  void reset(Eigen::Index rows, Eigen::Index cols) {
    m_.setZero(rows, cols);
    v_.setZero(rows, cols);
    beta1_t_ = beta2_t_ = 1.0;
  }
  // Whether steps of this shape have been taken since the last reset (their moments can go on).
  bool started(Eigen::Index rows, Eigen::Index cols) const {
    return beta1_t_ < 1.0 && m_.rows() == rows && m_.cols() == cols;
  }
  // The step to add to the parameters for gradient g, at `rate` (the largest move per step in
  // each coordinate, about).
  template <class G>
  const Mat& step(const G& g, double rate) {
    beta1_t_ *= kBeta1;
    beta2_t_ *= kBeta2;
    m_ = kBeta1 * m_ + (1.0 - kBeta1) * g;
    v_ = kBeta2 * v_ + (1.0 - kBeta2) * g.cwiseAbs2();
    step_.resize(g.rows(), g.cols());
    step_.array() = rate * (m_.array() / (1.0 - beta1_t_)) / ((v_.array() / (1.0 - beta2_t_)).sqrt() + kEpsilon);
    return step_;
  }

 private:
  Mat m_, v_, step_;
  double beta1_t_ = 1.0, beta2_t_ = 1.0;  // beta^t, for the bias correction
};

}  // namespace commap::estimation
