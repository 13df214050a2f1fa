// Models from Pinocchio's text serialization (jacomp/model-io.hpp).
#include <fstream>
#include <stdexcept>

#include <pinocchio/serialization.hpp>

#include "jacomp/model-io.hpp"

namespace jacomp
{
  pinocchio::Model model_from_string(const std::string & text)
  {
    pinocchio::Model model;
    try
    {
      model.loadFromString(text);
    }
    catch (const std::exception & error)
    {
      throw std::invalid_argument(std::string("not a Pinocchio model text: ") + error.what());
    }
    return model;
  }

  pinocchio::Model model_from_file(const std::string & path)
  {
    std::ifstream file(path);
    if (!file)
      throw std::invalid_argument("cannot read the model file " + path);
    return model_from_string(std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()));
  }
} // namespace jacomp
