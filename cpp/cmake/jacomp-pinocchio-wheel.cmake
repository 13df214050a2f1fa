# Pinocchio and Eigen from the Python wheels `pin` and `cmeel-eigen` (their cmeel.prefix):
# the imported target jacomp::pinocchio, explicit template instantiation from libpinocchio_default.
# JACOMP_CMEEL_PREFIX may be given; otherwise the Python interpreter that has `pin` tells it.
if(NOT JACOMP_CMEEL_PREFIX)
  if(NOT Python_EXECUTABLE)
    find_package(Python 3 COMPONENTS Interpreter REQUIRED)
  endif()
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
    OUTPUT_VARIABLE JACOMP_CMEEL_PREFIX
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
    RESULT_VARIABLE _jacomp_cmeel_result)
  if(NOT _jacomp_cmeel_result EQUAL 0 OR NOT EXISTS "${JACOMP_CMEEL_PREFIX}/include/pinocchio")
    message(FATAL_ERROR "jacomp: no Pinocchio wheel for ${Python_EXECUTABLE}: pip install pin cmeel-eigen")
  endif()
endif()
if(NOT EXISTS "${JACOMP_CMEEL_PREFIX}/include/eigen3/Eigen")
  message(FATAL_ERROR "jacomp: no Eigen under ${JACOMP_CMEEL_PREFIX}: pip install cmeel-eigen")
endif()
find_library(JACOMP_PINOCCHIO_LIBRARY pinocchio_default PATHS "${JACOMP_CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
find_library(JACOMP_BOOST_SERIALIZATION_LIBRARY boost_serialization PATHS "${JACOMP_CMEEL_PREFIX}/lib" NO_DEFAULT_PATH REQUIRED)
if(NOT TARGET jacomp::pinocchio)
  add_library(jacomp::pinocchio INTERFACE IMPORTED)
  set_target_properties(jacomp::pinocchio PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${JACOMP_CMEEL_PREFIX}/include;${JACOMP_CMEEL_PREFIX}/include/eigen3"
    # the wheel's own definitions (pinocchioTargets.cmake), and its explicit instantiations
    INTERFACE_COMPILE_DEFINITIONS "BOOST_MPL_LIMIT_LIST_SIZE=30;BOOST_MPL_LIMIT_VECTOR_SIZE=30;BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS;BOOST_FUSION_INVOKE_MAX_ARITY=12;PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION"
    INTERFACE_LINK_LIBRARIES "${JACOMP_PINOCCHIO_LIBRARY};${JACOMP_BOOST_SERIALIZATION_LIBRARY}")
endif()
set(JACOMP_CMEEL_LIBDIR "${JACOMP_CMEEL_PREFIX}/lib")
