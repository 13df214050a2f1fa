// Damping policies beyond a fixed k: the SR weighting chosen from the Jacobian at each sample
// (jacomp.damping: Nakamura & Hanafusa 1986, Chiaverini 1997, Buss & Kim 2005).
#pragma once

#include <cmath>

#include <Eigen/SVD>

#include "jacomp/inverses.hpp"

namespace jacomp
{
  /// The SR-inverse (eq. 16) with a weighting k chosen from J's singular values at each sample:
  /// what the policies below share.
  class SingularValueDamping : public Inverse
  {
  public:
    /// The weighting k for J (m, n).
    virtual double damping(const Eigen::Ref<const Eigen::MatrixXd> & J) = 0;
    void resize(Eigen::Index m, Eigen::Index n) override;
    InverseSolution solve(
      const Eigen::Ref<const Eigen::MatrixXd> & J,
      const Eigen::Ref<const Eigen::VectorXd> & rhs,
      Eigen::Ref<Eigen::VectorXd> v) override;

  protected:
    /// J's singular values, decreasing (valid until the next call).
    const Eigen::VectorXd & singular_values(const Eigen::Ref<const Eigen::MatrixXd> & J);

  private:
    SRInverse sr_{0.0};
    Eigen::MatrixXd J_; // JacobiSVD::compute takes a MatrixXd: a copy without allocation
    Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  };

  /// k = k_0 (1 - w/w_0)² for w = sqrt(det(J Jᵀ)) = Π σ_i < w_0, else 0 (Nakamura & Hanafusa).
  class ManipulabilityDamping : public SingularValueDamping
  {
  public:
    /// Throws std::invalid_argument unless w0, k0 > 0.
    ManipulabilityDamping(double w0, double k0);
    double damping(const Eigen::Ref<const Eigen::MatrixXd> & J) override;
    std::unique_ptr<Inverse> clone() const override;

  private:
    double w0_, k0_;
  };

  /// k = (1 - (σ_m/ε)²) k_max for the smallest singular value σ_m < ε, else 0 (Chiaverini).
  class SigmaMinDamping : public SingularValueDamping
  {
  public:
    /// Throws std::invalid_argument unless epsilon, k_max > 0.
    SigmaMinDamping(double epsilon, double k_max);
    double damping(const Eigen::Ref<const Eigen::MatrixXd> & J) override;
    std::unique_ptr<Inverse> clone() const override;

  private:
    double epsilon_, k_max_;
  };

  /// Buss & Kim's selectively damped least squares at the sample period T
  /// (jacomp.damping.SelectivelyDampedLS): each singular direction's joint increment clamped by
  /// min(1, N_i / M_i) γ_max, then the sum by γ_max (rad per sample).
  class SelectivelyDampedLS : public Inverse
  {
  public:
    /// Throws std::invalid_argument unless T, gamma_max > 0.
    explicit SelectivelyDampedLS(double T, double gamma_max = M_PI / 4);
    void resize(Eigen::Index m, Eigen::Index n) override;
    InverseSolution solve(
      const Eigen::Ref<const Eigen::MatrixXd> & J,
      const Eigen::Ref<const Eigen::VectorXd> & rhs,
      Eigen::Ref<Eigen::VectorXd> v) override;
    std::unique_ptr<Inverse> clone() const override;

  private:
    double T_, gamma_max_;
    Eigen::MatrixXd J_;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
    Eigen::VectorXd step_, phi_, rho_;
  };
} // namespace jacomp
