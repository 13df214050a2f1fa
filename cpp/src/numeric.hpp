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
  } // namespace internal
} // namespace jacomp
