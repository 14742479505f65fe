cmake_minimum_required(VERSION 3.22)
project(graspkit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(graspkit REQUIRED)
# Every exported target, each by its namespaced name.
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE graspkit::core graspkit::config graspkit::data graspkit::vision
                      graspkit::calibration graspkit::motion graspkit::pipeline graspkit::nets graspkit::sim
                      graspkit::sim_bridge graspkit::synth graspkit::calibration_study graspkit::benchmarks)
# The README's C++ example, verbatim (run.cmake checks that the README holds this file).
add_executable(pipeline_example pipeline_example.cpp)
target_link_libraries(pipeline_example PRIVATE graspkit::pipeline graspkit::vision)
