// Inverses of the stacked Jacobian: Moore–Penrose pseudoinverse (eq. 2) and SR-inverse (eq. 16).
#pragma once

#include <limits>
#include <memory>

#include <Eigen/Core>

#include "jacomp/status.hpp"

namespace jacomp
{
  /// Largest cond(J J^T) the pseudoinverse accepts (jacomp.inverses.DEFAULT_MAX_CONDITION).
  constexpr double DEFAULT_MAX_CONDITION = 1e12;
  /// SR-inverse weighting k (jacomp.inverses.DEFAULT_K).
  constexpr double DEFAULT_K = 1e-4;

  /// What an inverse reports beside q̇ (jacomp.inverses.InverseSolution).
  struct InverseSolution
  {
    Status status = Status::OK;
    /// Estimated cond(J J^T + k I), inf when singular.
    double condition = 0.0;
    /// The weighting used (0 for the pseudoinverse, NaN for SDLS).
    double k = 0.0;
    /// The bound the condition broke (SINGULAR_JACOBIAN).
    double limit = std::numeric_limits<double>::infinity();
  };

  /// y = G^-1 rhs for G = J J^T + k I by Cholesky, and the estimate of cond(G) (inf when
  /// singular) that LAPACK's dpocon gives (Hager and Higham's 1-norm estimator, dlacn2).
  class GramSolver
  {
  public:
    /// Preallocate for J of shape (m, n).
    void resize(Eigen::Index m, Eigen::Index n);
    /// cond(G) estimate; y (m) holds G^-1 rhs when it is finite.
    double solve(
      const Eigen::Ref<const Eigen::MatrixXd> & J,
      double k,
      const Eigen::Ref<const Eigen::VectorXd> & rhs,
      Eigen::Ref<Eigen::VectorXd> y);

  private:
    bool factor();                         // upper Cholesky G = U^T U in place, as dpotrf
    void apply_inverse(Eigen::VectorXd & x) const; // x := G^-1 x
    double inverse_norm_estimate();        // ‖G^-1‖_1, as dlacn2
    Eigen::MatrixXd Jt_, G_;
    Eigen::VectorXd x_, v_;
    Eigen::VectorXi sign_;
  };

  /// An inverse of J (m, n): q̇ = J^inv rhs, allocation-free after `resize`.
  class Inverse
  {
  public:
    virtual ~Inverse() = default;
    /// Preallocate for J of shape (m, n).
    virtual void resize(Eigen::Index m, Eigen::Index n) = 0;
    virtual InverseSolution solve(
      const Eigen::Ref<const Eigen::MatrixXd> & J,
      const Eigen::Ref<const Eigen::VectorXd> & rhs,
      Eigen::Ref<Eigen::VectorXd> v) = 0;
    virtual std::unique_ptr<Inverse> clone() const = 0;
  };

  /// q̇ = J^T (J J^T + k I)^-1 rhs through a `GramSolver`: what the pseudoinverse (k = 0) and
  /// the SR-inverse share.
  class GramInverse : public Inverse
  {
  public:
    void resize(Eigen::Index m, Eigen::Index n) override;

  protected:
    /// SINGULAR_JACOBIAN when G = J J^T + k I is singular or its condition exceeds ``limit``.
    InverseSolution solve_gram(
      double k,
      double limit,
      const Eigen::Ref<const Eigen::MatrixXd> & J,
      const Eigen::Ref<const Eigen::VectorXd> & rhs,
      Eigen::Ref<Eigen::VectorXd> v);

  private:
    GramSolver gram_;
    Eigen::VectorXd y_;
  };

  /// J^# = J^T (J J^T)^-1, eq. (2); SINGULAR_JACOBIAN beyond ``max_condition``.
  class PseudoInverse : public GramInverse
  {
  public:
    /// Throws std::invalid_argument unless max_condition > 0.
    explicit PseudoInverse(double max_condition = DEFAULT_MAX_CONDITION);
    double max_condition() const { return max_condition_; }
    InverseSolution solve(
      const Eigen::Ref<const Eigen::MatrixXd> & J,
      const Eigen::Ref<const Eigen::VectorXd> & rhs,
      Eigen::Ref<Eigen::VectorXd> v) override;
    std::unique_ptr<Inverse> clone() const override;

  private:
    double max_condition_;
  };

  /// J^* = J^T (J J^T + k I)^-1, eq. (16), k >= 0; SINGULAR_JACOBIAN when J J^T + k I is.
  class SRInverse : public GramInverse
  {
  public:
    /// Throws std::invalid_argument unless k >= 0 and finite.
    explicit SRInverse(double k = DEFAULT_K);
    double k() const { return k_; }
    InverseSolution solve(
      const Eigen::Ref<const Eigen::MatrixXd> & J,
      const Eigen::Ref<const Eigen::VectorXd> & rhs,
      Eigen::Ref<Eigen::VectorXd> v) override;
    /// The same with the weighting ``k`` of this sample (the damping policies).
    InverseSolution solve_with(
      double k,
      const Eigen::Ref<const Eigen::MatrixXd> & J,
      const Eigen::Ref<const Eigen::VectorXd> & rhs,
      Eigen::Ref<Eigen::VectorXd> v);
    std::unique_ptr<Inverse> clone() const override;

  private:
    double k_;
  };
} // namespace jacomp
