// Test models: Pinocchio's sample humanoid (free-flyer, 28 joints) and manipulator (6 joints).
#pragma once

#include <pinocchio/multibody/sample-models.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

namespace jacomp_test
{
  inline pinocchio::Model humanoid()
  {
    pinocchio::Model model;
    pinocchio::buildModels::humanoid(model, true);
    return model;
  }

  inline pinocchio::Model manipulator()
  {
    pinocchio::Model model;
    pinocchio::buildModels::manipulator(model);
    return model;
  }

  /// A configuration near the neutral one, joints moved by ``spread`` rad (seeded, deterministic).
  inline Eigen::VectorXd configuration(const pinocchio::Model & model, double spread, unsigned seed)
  {
    Eigen::VectorXd q = pinocchio::neutral(model);
    const int first = model.joints[1].shortname() == "JointModelFreeFlyer" ? 7 : 0;
    for (int i = first; i < model.nq; ++i)
    {
      seed = seed * 1103515245u + 12345u;
      q[i] += spread * (2.0 * ((seed >> 8) & 0xffff) / 65535.0 - 1.0);
    }
    return q;
  }
} // namespace jacomp_test
