# graspkit-lab: the research protocol (k-fold runs, compare, misses, folds-export, the benches),
# on the command code it shares with graspkit (graspkit_cli). Built and tested, not installed.
add_executable(graspkit-lab main.cpp cmd_bench.cpp cmd_bench_serve.cpp cmd_compare.cpp cmd_diagnose.cpp)
target_link_libraries(graspkit-lab PRIVATE graspkit_cli)
