# graspkit-lab: the research protocol (k-fold runs, compare, misses, folds-export, the benches),
# on the command code it shares with graspkit (graspkit_cli). Built and tested, not installed.
# Its command files are compiled with their layer (apps/graspkit/not_built.cpp stands in without it).
add_executable(graspkit-lab main.cpp)
target_link_libraries(graspkit-lab PRIVATE graspkit_cli)
if(GRASPKIT_HAS_NETS)
  target_sources(graspkit-lab PRIVATE cmd_bench.cpp cmd_compare.cpp cmd_diagnose.cpp)
endif()
if(GRASPKIT_HAS_SERVE)
  target_sources(graspkit-lab PRIVATE cmd_bench_serve.cpp)
endif()
