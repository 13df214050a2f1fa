add_executable(jacomp_bench_step bench_step.cpp)
target_link_libraries(jacomp_bench_step PRIVATE jacomp)
set_target_properties(jacomp_bench_step PROPERTIES INSTALL_RPATH "$ORIGIN/../lib;${rpath}")
install(TARGETS jacomp_bench_step RUNTIME DESTINATION ${root}bin)
