// Small numeric helpers shared by the sources (not installed).
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace jacomp
{
  namespace internal
  {
    constexpr double INF = std::numeric_limits<double>::infinity();

    inline bool all_finite(const Eigen::Ref<const Eigen::VectorXd> & x)
    {
      for (Eigen::Index i = 0; i < x.size(); ++i)
        if (!std::isfinite(x[i]))
          return false;
      return true;
    }

    /// Every |x_i| <= bound (so finite: NaN fails the comparison).
    inline bool all_within(const Eigen::Ref<const Eigen::VectorXd> & x, double bound)
    {
      for (Eigen::Index i = 0; i < x.size(); ++i)
        if (!(std::abs(x[i]) <= bound))
          return false;
      return true;
    }
  } // namespace internal
} // namespace jacomp
