// Pseudoinverse, SR-inverse and the damping policies (jacomp/inverses.hpp, damping.hpp).
#include <cmath>
#include <limits>
#include <stdexcept>

#include "numeric.hpp"
#include "jacomp/damping.hpp"
#include "jacomp/inverses.hpp"

namespace jacomp
{
  using internal::all_finite;
  using internal::INF;

  namespace
  {
    Eigen::Index idamax(const Eigen::VectorXd & x) // first index of the largest |x_i|, as BLAS
    {
      Eigen::Index best = 0;
      for (Eigen::Index i = 1; i < x.size(); ++i)
        if (std::abs(x[i]) > std::abs(x[best]))
          best = i;
      return best;
    }

    double asum(const Eigen::VectorXd & x)
    {
      double sum = 0.0;
      for (Eigen::Index i = 0; i < x.size(); ++i)
        sum += std::abs(x[i]);
      return sum;
    }

    double sign_of(double x) { return x >= 0.0 ? 1.0 : -1.0; }
  } // namespace

  void GramSolver::resize(Eigen::Index m, Eigen::Index n)
  {
    Jt_ = Eigen::MatrixXd::Zero(n, m);
    G_ = Eigen::MatrixXd::Zero(m, m);
    x_ = Eigen::VectorXd::Zero(m);
    v_ = Eigen::VectorXd::Zero(m);
    sign_ = Eigen::VectorXi::Zero(m);
  }

  bool GramSolver::factor()
  {
    const Eigen::Index m = G_.rows();
    for (Eigen::Index j = 0; j < m; ++j)
    {
      double ajj = G_(j, j);
      for (Eigen::Index k = 0; k < j; ++k)
        ajj -= G_(k, j) * G_(k, j);
      if (!(ajj > 0.0)) // not positive definite, or NaN (dpotrf's info > 0)
        return false;
      ajj = std::sqrt(ajj);
      G_(j, j) = ajj;
      for (Eigen::Index i = j + 1; i < m; ++i)
      {
        double gji = G_(j, i);
        for (Eigen::Index k = 0; k < j; ++k)
          gji -= G_(k, j) * G_(k, i);
        G_(j, i) = gji / ajj;
      }
    }
    return true;
  }

  void GramSolver::apply_inverse(Eigen::VectorXd & x) const
  {
    const Eigen::Index m = G_.rows();
    for (Eigen::Index i = 0; i < m; ++i) // U^T w = x
    {
      double s = x[i];
      for (Eigen::Index k = 0; k < i; ++k)
        s -= G_(k, i) * x[k];
      x[i] = s / G_(i, i);
    }
    for (Eigen::Index i = m - 1; i >= 0; --i) // U y = w
    {
      double s = x[i];
      for (Eigen::Index k = i + 1; k < m; ++k)
        s -= G_(i, k) * x[k];
      x[i] = s / G_(i, i);
    }
  }

  double GramSolver::inverse_norm_estimate()
  {
    // LAPACK's dlacn2 with A = G^-1 (symmetric, so A^T x = A x): the same iterations
    const Eigen::Index n = G_.rows();
    x_.setConstant(1.0 / static_cast<double>(n));
    apply_inverse(x_);
    if (n == 1)
      return std::abs(x_[0]);
    double est = asum(x_);
    for (Eigen::Index i = 0; i < n; ++i)
    {
      x_[i] = sign_of(x_[i]);
      sign_[i] = static_cast<int>(x_[i]);
    }
    apply_inverse(x_);
    Eigen::Index j = idamax(x_);
    int iteration = 2;
    while (true)
    {
      x_.setZero();
      x_[j] = 1.0;
      apply_inverse(x_);
      v_ = x_;
      const double est_old = est;
      est = asum(v_);
      bool repeated = true;
      for (Eigen::Index i = 0; i < n && repeated; ++i)
        repeated = static_cast<int>(sign_of(x_[i])) == sign_[i];
      if (repeated || est <= est_old) // converged, or cycling
        break;
      for (Eigen::Index i = 0; i < n; ++i)
      {
        x_[i] = sign_of(x_[i]);
        sign_[i] = static_cast<int>(x_[i]);
      }
      apply_inverse(x_);
      const Eigen::Index j_last = j;
      j = idamax(x_);
      if (x_[j_last] != std::abs(x_[j]) && iteration < 5)
      {
        ++iteration;
        continue;
      }
      break;
    }
    double alternating = 1.0;
    for (Eigen::Index i = 0; i < n; ++i)
    {
      x_[i] = alternating * (1.0 + static_cast<double>(i) / static_cast<double>(n - 1));
      alternating = -alternating;
    }
    apply_inverse(x_);
    const double temp = 2.0 * (asum(x_) / static_cast<double>(3 * n));
    if (temp > est)
      est = temp;
    return est;
  }

  double GramSolver::solve(
    const Eigen::Ref<const Eigen::MatrixXd> & J,
    double k,
    const Eigen::Ref<const Eigen::VectorXd> & rhs,
    Eigen::Ref<Eigen::VectorXd> y)
  {
    const Eigen::Index m = J.rows();
    // G = J J^T + k I from dot products of J's rows, contiguous in a copy of J^T: for these few
    // rows cheaper than a general matrix product
    Jt_ = J.transpose();
    for (Eigen::Index j = 0; j < m; ++j)
    {
      for (Eigen::Index i = 0; i <= j; ++i)
        G_(i, j) = G_(j, i) = Jt_.col(i).dot(Jt_.col(j));
      G_(j, j) += k;
    }
    double norm = 0.0; // dlange('1'): the largest absolute column sum
    for (Eigen::Index j = 0; j < m; ++j)
      norm = std::max(norm, G_.col(j).cwiseAbs().sum());
    if (!std::isfinite(norm) || !factor())
      return INF;
    x_ = rhs;
    apply_inverse(x_);
    y = x_;
    if (norm == 0.0)
      return INF;
    const double inverse_norm = inverse_norm_estimate();
    if (inverse_norm == 0.0)
      return INF;
    const double rcond = (1.0 / inverse_norm) / norm; // as dpocon
    return rcond > 0.0 ? 1.0 / rcond : INF;
  }

  void GramInverse::resize(Eigen::Index m, Eigen::Index n)
  {
    gram_.resize(m, n);
    y_ = Eigen::VectorXd::Zero(m);
  }

  InverseSolution GramInverse::solve_gram(
    double k,
    double limit,
    const Eigen::Ref<const Eigen::MatrixXd> & J,
    const Eigen::Ref<const Eigen::VectorXd> & rhs,
    Eigen::Ref<Eigen::VectorXd> v)
  {
    InverseSolution solution;
    solution.condition = gram_.solve(J, k, rhs, y_);
    solution.k = k;
    solution.limit = limit;
    if (!(solution.condition <= limit) || std::isinf(solution.condition))
    {
      solution.status = Status::SINGULAR_JACOBIAN;
      return solution;
    }
    v.noalias() = J.transpose() * y_;
    return solution;
  }

  PseudoInverse::PseudoInverse(double max_condition)
  : max_condition_(max_condition)
  {
    if (!(max_condition > 0.0) || !std::isfinite(max_condition))
      throw std::invalid_argument("max_condition must be a finite positive number");
  }

  InverseSolution PseudoInverse::solve(
    const Eigen::Ref<const Eigen::MatrixXd> & J,
    const Eigen::Ref<const Eigen::VectorXd> & rhs,
    Eigen::Ref<Eigen::VectorXd> v)
  {
    return solve_gram(0.0, max_condition_, J, rhs, v);
  }

  std::unique_ptr<Inverse> PseudoInverse::clone() const { return std::make_unique<PseudoInverse>(max_condition_); }

  SRInverse::SRInverse(double k)
  : k_(k)
  {
    if (!(k >= 0.0) || !std::isfinite(k))
      throw std::invalid_argument("k (SR-inverse weighting) must be a finite number >= 0");
  }

  InverseSolution SRInverse::solve_with(
    double k,
    const Eigen::Ref<const Eigen::MatrixXd> & J,
    const Eigen::Ref<const Eigen::VectorXd> & rhs,
    Eigen::Ref<Eigen::VectorXd> v)
  {
    return solve_gram(k, INF, J, rhs, v); // singular only when G is
  }

  InverseSolution SRInverse::solve(
    const Eigen::Ref<const Eigen::MatrixXd> & J,
    const Eigen::Ref<const Eigen::VectorXd> & rhs,
    Eigen::Ref<Eigen::VectorXd> v)
  {
    return solve_with(k_, J, rhs, v);
  }

  std::unique_ptr<Inverse> SRInverse::clone() const { return std::make_unique<SRInverse>(k_); }

  namespace
  {
    void positive(double value, const char * what)
    {
      if (!(value > 0.0) || !std::isfinite(value))
        throw std::invalid_argument(std::string(what) + " must be a finite positive number");
    }
  } // namespace

  void SingularValueDamping::resize(Eigen::Index m, Eigen::Index n)
  {
    sr_.resize(m, n);
    J_ = Eigen::MatrixXd::Zero(m, n);
    svd_ = Eigen::JacobiSVD<Eigen::MatrixXd>(m, n);
  }

  const Eigen::VectorXd & SingularValueDamping::singular_values(const Eigen::Ref<const Eigen::MatrixXd> & J)
  {
    J_ = J;
    svd_.compute(J_);
    return svd_.singularValues();
  }

  InverseSolution SingularValueDamping::solve(
    const Eigen::Ref<const Eigen::MatrixXd> & J,
    const Eigen::Ref<const Eigen::VectorXd> & rhs,
    Eigen::Ref<Eigen::VectorXd> v)
  {
    return sr_.solve_with(damping(J), J, rhs, v);
  }

  ManipulabilityDamping::ManipulabilityDamping(double w0, double k0)
  : w0_(w0)
  , k0_(k0)
  {
    positive(w0, "w0 (manipulability threshold)");
    positive(k0, "k0 (largest damping)");
  }

  double ManipulabilityDamping::damping(const Eigen::Ref<const Eigen::MatrixXd> & J)
  {
    const Eigen::VectorXd & sigma = singular_values(J);
    double w = 1.0;
    for (Eigen::Index i = 0; i < sigma.size(); ++i)
      w *= sigma[i];
    const double ratio = 1.0 - w / w0_;
    return w < w0_ ? k0_ * (ratio * ratio) : 0.0;
  }

  std::unique_ptr<Inverse> ManipulabilityDamping::clone() const
  {
    return std::make_unique<ManipulabilityDamping>(w0_, k0_);
  }

  SigmaMinDamping::SigmaMinDamping(double epsilon, double k_max)
  : epsilon_(epsilon)
  , k_max_(k_max)
  {
    positive(epsilon, "epsilon (singular-region width)");
    positive(k_max, "k_max (largest damping)");
  }

  double SigmaMinDamping::damping(const Eigen::Ref<const Eigen::MatrixXd> & J)
  {
    const Eigen::VectorXd & sigma = singular_values(J);
    const double sigma_min = sigma[sigma.size() - 1];
    const double ratio = sigma_min / epsilon_;
    return sigma_min < epsilon_ ? (1.0 - ratio * ratio) * k_max_ : 0.0;
  }

  std::unique_ptr<Inverse> SigmaMinDamping::clone() const
  {
    return std::make_unique<SigmaMinDamping>(epsilon_, k_max_);
  }

  SelectivelyDampedLS::SelectivelyDampedLS(double T, double gamma_max)
  : T_(T)
  , gamma_max_(gamma_max)
  {
    positive(gamma_max, "gamma_max (rad per sample)");
    positive(T, "T (sample period, s)");
  }

  void SelectivelyDampedLS::resize(Eigen::Index m, Eigen::Index n)
  {
    J_ = Eigen::MatrixXd::Zero(m, n);
    svd_ = Eigen::JacobiSVD<Eigen::MatrixXd>(m, n, Eigen::ComputeThinU | Eigen::ComputeThinV);
    step_ = Eigen::VectorXd::Zero(n);
    phi_ = Eigen::VectorXd::Zero(n);
    rho_ = Eigen::VectorXd::Zero(n);
  }

  namespace
  {
    // scale a vector down to a largest entry of at most ``bound``
    void clamp_max_abs(Eigen::Ref<Eigen::VectorXd> vector, double bound)
    {
      const double largest = vector.cwiseAbs().maxCoeff();
      if (!(largest <= bound))
        vector *= bound / largest;
    }
  } // namespace

  InverseSolution SelectivelyDampedLS::solve(
    const Eigen::Ref<const Eigen::MatrixXd> & J,
    const Eigen::Ref<const Eigen::VectorXd> & rhs,
    Eigen::Ref<Eigen::VectorXd> v)
  {
    InverseSolution solution;
    solution.k = std::numeric_limits<double>::quiet_NaN();
    J_ = J;
    svd_.compute(J_);
    const auto & sigma = svd_.singularValues();
    const auto & U = svd_.matrixU();
    const auto & V = svd_.matrixV();
    if (!(sigma[0] > 0.0))
    {
      solution.status = Status::SINGULAR_JACOBIAN;
      solution.condition = INF;
      return solution;
    }
    const double eps = std::numeric_limits<double>::epsilon();
    const double cutoff = eps * static_cast<double>(std::max(J.rows(), J.cols())) * sigma[0];
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < sigma.size(); ++i)
      rank += sigma[i] > cutoff ? 1 : 0;
    for (Eigen::Index j = 0; j < J.cols(); ++j)
      rho_[j] = J.col(j).cwiseAbs().sum();
    step_.setZero();
    for (Eigen::Index i = 0; i < rank; ++i)
    {
      double alpha = 0.0;
      for (Eigen::Index l = 0; l < J.rows(); ++l)
        alpha += U(l, i) * (rhs[l] * T_);
      const double n_i = U.col(i).cwiseAbs().sum();
      const double m_i = V.col(i).cwiseAbs().dot(rho_) / sigma[i];
      const double gamma = std::min(1.0, n_i / m_i) * gamma_max_;
      phi_ = (alpha / sigma[i]) * V.col(i);
      clamp_max_abs(phi_, gamma);
      step_ += phi_;
    }
    clamp_max_abs(step_, gamma_max_);
    const double ratio = sigma[0] / sigma[rank - 1];
    solution.condition = rank == J.rows() ? ratio * ratio : INF;
    v = step_ / T_;
    return solution;
  }

  std::unique_ptr<Inverse> SelectivelyDampedLS::clone() const
  {
    return std::make_unique<SelectivelyDampedLS>(T_, gamma_max_);
  }
} // namespace jacomp
