// Robot models to and from Pinocchio's text serialization (what `pin.Model.saveToString` writes).
#pragma once

#include <string>

#include <pinocchio/multibody.hpp>

namespace jacomp
{
  /// A model from the text of `pinocchio.Model.saveToString()` (or a file of
  /// `saveToText`); throws std::invalid_argument when it cannot be read.
  pinocchio::Model model_from_string(const std::string & text);
  pinocchio::Model model_from_file(const std::string & path);
} // namespace jacomp
