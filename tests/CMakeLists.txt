find_package(GTest REQUIRED)
include(GoogleTest)
find_package(Threads REQUIRED)

# Two tiers (issue 25): every test carries the ctest label `fast` or `slow`. `make test` runs
# both; `make test-fast` (ctest -L fast) is the inner loop and must stay under 3 minutes on 2
# cores after a build.
#
# The rule: a test that takes 3 s or more in a whole `ctest -j 2` run (Release, 2 cores) is slow,
# and is named here as a gtest filter pattern (Suite.Name, `*` allowed). A test that is not named
# is fast, unless its binary is declared SLOW (then all its tests are slow; none is today). The
# list is by name, not by binary, so a test keeps its tier when its file moves to another binary;
# a name that matches nothing is harmless. Measure with `ctest -j 2 -O times.log` (each test's
# time). Measured 2026-12-25 on the shared 2-core machine (the whole suite took 19 min there,
# 6 min on a quiet one); every test binary but calibration_sim_tests keeps fast tests.
set(GRASPKIT_SLOW_TESTS
  BenchServeCli.ServerInAChildProcessAnswersAndStopsCleanly
  CalibrateCli.IntrinsicsErrorsAreOneLine
  CalibrateCli.IntrinsicsFromSyntheticViewsRejectingTheBadOnes
  CalibrateHandEyeCli.ErrorsAreOneLine
  CalibrateHandEyeCli.EyeInHandWritesTheCameraInTheFlange
  CalibrateHandEyeCli.RecoversTheCameraInTheBase
  CalibrateIntrinsics.DistortionModelsGiveTheirCoefficientCounts
  CalibrateIntrinsics.RecoversADistortedCamera
  CalibrationSimCli.BadOptionsAreOneLine
  CalibrationSimCli.TheSimulatedRigCalibratesBackToItsTruth
  Cli.DatasetErrors
  Cli.DatasetStatsOnFixtures
  Cli.DrawWritesAndKeepsOldOutputOnError
  Cli.HelpAndVersion
  Cli.ScoreErrors
  Cli.ScorePoolsSeveralFolders
  Cli.ScoreSelfIsOneAndShiftedIsZero
  Cli.UsageErrorsExitTwo
  CliShared.StatsAndScoreOnCornell01
  Clutter.TwoFailuresInARowEndTheRound
  ClutterCli.AnObjectSetRunsInTheHighFidelityCell
  ClutterCli.BadValuesAreOneLineErrors
  ClutterCli.OracleJsonHasTheSummaryKeys
  CompareCli.FoldsExportDropsTheGroundTruthAndCompareReadsTheCopy
  CompareCli.FoldsExportRefusesWhatItCannotWrite
  CompareCli.PairsImagesPerFoldAndPooled
  CompareCli.RefusesWhatCannotBePaired
  CompareCli.StrictAboutFoldFiles
  DemoCli.BoxDemoStaysReachable
  DemoCli.MissingModelNamesThePath
  DemoCli.OwnImageStopsAtTheJoints
  DemoCli.TheDefaultTableGivesFourObjectsEachGraspedOnItself
  DemoCli.TheWholeLoopWritesItsReportAndFiles
  DepthCli.AGraspWhereTheLensModelFoldsOverIsADataError
  DepthCli.AWrongScaleNamesTheMedian
  DepthCli.AllHolesIsAnError
  DepthCli.DetectTakesTheScaleToo
  DepthCli.MillimetrePngGivesTheTiffsPose
  DepthCli.MostlyHolesWarnsAndRuns
  DepthCli.PoseUndistortsWithTheCamerasDistortion
  DepthCli.SixteenBitWithoutAScaleSaysWhatToGive
  DetectStage2Cli.ABackgroundMasksTheImageAndIsReported
  DetectStage2Cli.AStageOneModelGivesOneObjectWithTheTopGrasp
  DetectStage2Cli.BadInputsAreOneLineErrors
  DetectStage2Cli.EvalVariantsScoreTheSameForAStageOneModel
  DetectStage2Cli.EveryVariantGivesStageOnesGraspWithoutStageTwoHeads
  DetectStage2Cli.ImageOnlyGivesTheImagePartAndSaysWhy
  DetectStage2Cli.NanDepthAtTheGraspIsTheObjectsStatusNotACrash
  DetectStage2Cli.ObjectsFromDepthAreWhatStandsOnTheTable
  DetectStage2Cli.RefinedVariantAndTestTimeAugmentation
  DetectStage2Cli.WithDepthCameraHandEyeAndRobotEveryPartIsThere
  DistributedCli.*
  HighFidelityScene.CompilesAndFollowsTheUr5eDhTable
  HighFidelityScene.MeshVerticesStayInTheObjectFrame
  IkCli.BadInputExitsTwo
  IkCli.EverySolverReachesAReachablePose
  IkCli.UnreachablePoseExitsOneWithTheReason
  MasksCli.Errors
  MasksCli.HeightThresholdAboveTheBoxFindsNothing
  NetsCli.BadValuesAreUsageErrors
  NetsCli.BenchTrainTimesATrainingStep
  NetsCli.BenchTrainTimesEachVariantAndRejectsUnknownOnes
  NetsCli.FoldsTrainAndTestEachFoldAndResume
  NetsCli.PrintConfigIsStrictJsonThatRoundTrips
  NetsCli.TrainEvalDetectBench
  ObjectSet.ScannedObjectsLoadIntoTheHighFidelityCell
  ParsersCli.CorruptPngIsOneLine
  ParsersCli.DeepJsonIsOneLineNotACrash
  ParsersCli.LabelFilesWithBadNumbersOrBytesAreOneEscapedLine
  PoseCli.DemoGraspsWithTheDetector
  PoseCli.Errors
  PoseCli.MatchesTheDemo
  ProductCli.AccurateIsTheMirrorsAndTheZoom
  ProductCli.EveryCommandsHelpFitsOneScreen
  ProductCli.TheResearchProtocolIsTheLabs
  ProductCli.TrainReadsItsRecipeFromAStrictConfigFile
  ServeCli.BadStartUpIsOneLine
  ServeCli.DetectRemoteEqualsDetectAndTheServerStopsCleanly
  ServeCli.HelpFitsOneScreen
  ShippedModel.LoadsAndFindsGraspsOnCornellFrames
  SimCli.Errors
  SimCli.FourObjectsSideBySideAreFourObjectsFromDepth
  SimCli.RenderChecksEveryOutputBeforeWriting
  SimCli.RenderJsonReportsTheFrameTime
  SimCli.RenderWritesAnImage
  SimCli.RenderWritesTheEmptySceneAsBackground
  SimCli.TorquePlotKeepsTheJsonClean
  SimCli.TrialsOracle
  SimCli.TrialsWithTheDetectorReportEveryVariant
  SimulatedDemo.ObjectsFromTheDepthMeasureBetterThanTheMaskOnItsTables
  SynthCli.BadInputIsOneLineAndWritesNothing
  SynthCli.ShardsTogetherAreTheWholeSetByteForByte
  SynthCli.WritesACornellFolderThatEveryCommandReads
  SynthScenes.ObjectsLieApartOnThePlatform
  SynthScenes.YcbScenesHaveMasksBoxesAndLiftedLabels
  SynthSet.CornellReadsTheFolder
  SynthSet.EveryPositiveLabelLiftsAgain
  SynthSet.LabelsScoreOneAgainstThemselves
  SynthSet.MasksBoxesAndCalibrationAreThoseOfTheScene
  SynthSet.SameSeedSameBytesWhateverTheJobs
  TorchvisionWeights.NamesMapToTorchvisions
  TorchvisionWeights.RefusesWithOneLineErrors
  TorchvisionWeights.TrainingStartsFromTheBackboneWeights
  Train.CenterHeadOnItsOwnBackboneLearnsTheBoxes
  Train.InitWeightsStartFromAnotherRunAndRejectAnotherArchitecture
  Train.QualityHeadTrainsAndScoresStayProbabilities
  Train.ResumeContinuesTheRunAndRejectsAnotherArchitecture
  Train.StageTwoHeadsLearnTheMasksAndBoxes
  Train.StopRequestCheckpointsAtTheIterationAndResumes
  Train.TinyDetectorOverfitsAFewImages
  TrainCli.BadArchitectureValuesAreUsageErrors
  TrainCli.FlippedBytesInTheModelAreOneLineError
  TrainCli.InterruptWritesACheckpointThatResumes
  TrainCli.UnwritableOutputIsCheckedUpFront
  UsageCli.EvalRefusesFlagsItWouldIgnore
  UsageCli.GridAndBackboneFlagsNameTheirRange
  UsageCli.ImageOutputsNeedAnImageExtension
  UsageCli.NegativeSeedsAreRefused
  UsageCli.NonFiniteNumbersNameTheFlag
  UsageCli.NonNumbersAreNamed
  UsageCli.OutputFilesNeedAnExistingFolder
  UsageCli.ThreadCountsHaveOneRange
)

# One test binary per layer keeps link time down; each file is one concept's tests.
# SLOW: every test of the binary is in the slow tier (for binaries whose every test is slow).
function(graspkit_test_binary name)
  cmake_parse_arguments(T "SLOW" "" "SOURCES;LIBS;ENV" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    GRASPKIT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    GRASPKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE Threads::Threads)
  # LABELS before ENVIRONMENT: an empty ENV drops out of the list and would take the next word.
  if(T_SLOW)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS slow TIMEOUT 600 ENVIRONMENT "${T_ENV}")
  else()
    # Two discoveries of one binary with disjoint filters: the listed tests, and the rest.
    list(JOIN GRASPKIT_SLOW_TESTS ":" slow)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${slow}"
                         PROPERTIES LABELS fast TIMEOUT 600 ENVIRONMENT "${T_ENV}")
    if(slow)
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${slow}"
                           PROPERTIES LABELS slow TIMEOUT 600 ENVIRONMENT "${T_ENV}")
    endif()
  endif()
endfunction()

graspkit_test_binary(core_tests SOURCES
    core/camera_test.cpp
    core/file_io_test.cpp
    core/grasp_pose_test.cpp
    core/grasp_refinement_test.cpp
    core/grasp_test.cpp
    core/jaw_clearance_test.cpp
    core/json_config_test.cpp
    core/miss_class_test.cpp
    core/paired_test_test.cpp
    core/rectangle_metric_test.cpp
    core/rotated_box_test.cpp
    core/rotated_iou_test.cpp
    core/stats_test.cpp
    core/strict_json_test.cpp
    core/text_test.cpp
    core/top_k_test.cpp
    core/kinematics/analytic_ik_test.cpp
    core/kinematics/fast_math_test.cpp
    core/kinematics/ga_newton_ik_test.cpp
    core/kinematics/ik_solve_test.cpp
    core/kinematics/robot_model_test.cpp
  LIBS graspkit::core graspkit::config)

graspkit_test_binary(motion_tests SOURCES
    motion/grasp_plan_test.cpp
    motion/trajectory_test.cpp
  LIBS graspkit::motion)

if(GRASPKIT_WITH_VISION)
  graspkit_test_binary(data_vision_tests SOURCES
      data/cornell_masks_test.cpp
      data/cornell_test.cpp
      data/dataset_stats_test.cpp
      data/splits_test.cpp
      vision/contact_sheet_test.cpp
      vision/distortion_test.cpp
      vision/draw_test.cpp
      vision/object_masks_test.cpp
    LIBS graspkit::data graspkit::vision opencv_calib3d)

  graspkit_test_binary(calibration_tests SOURCES
      calibration/board_pose_test.cpp
      calibration/board_test.cpp
      calibration/calibration_report_test.cpp
      calibration/chessboard_test.cpp
      calibration/hand_eye_test.cpp
      calibration/intrinsics_calibration_test.cpp
      calibration/robot_poses_test.cpp
    LIBS graspkit::calibration opencv_imgcodecs)

  graspkit_test_binary(cli_tests SOURCES
      cli/calibrate_cli_test.cpp
      cli/calibration_sim_cli_test.cpp
      cli/clutter_cli_test.cpp
      cli/compare_cli_test.cpp
      cli/demo_cli_test.cpp
      cli/depth_cli_test.cpp
      cli/detect_stage2_cli_test.cpp
      cli/foundation_cli_test.cpp
      cli/ik_cli_test.cpp
      cli/interrupt_cli_test.cpp
      cli/masks_cli_test.cpp
      cli/nets_cli_test.cpp
      cli/parsers_cli_test.cpp
      cli/product_cli_test.cpp
      cli/sim_cli_test.cpp
      cli/synth_cli_test.cpp
      cli/usage_cli_test.cpp
    LIBS graspkit::data graspkit::vision nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_tests PRIVATE GRASPKIT_EXE="$<TARGET_FILE:graspkit>"
                             GRASPKIT_LAB_EXE="$<TARGET_FILE:graspkit-lab>")
  add_dependencies(cli_tests graspkit graspkit-lab)

  # scripts/train-gpu.sh's train step on CPU with a tiny network (issue 16 item 5): what the GPU
  # machine runs, in seconds. It skips (77) when graspkit has no nets layer; without bash it is
  # not registered.
  find_program(GRASPKIT_BASH bash)
  if(GRASPKIT_BASH)
    add_test(NAME train_gpu_script_cpu
      COMMAND ${GRASPKIT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/train_gpu_cpu_test.sh
              ${PROJECT_SOURCE_DIR}/scripts/train-gpu.sh $<TARGET_FILE:graspkit-lab>)
    set_tests_properties(train_gpu_script_cpu PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
                         ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" LABELS slow)
  else()
    message(STATUS "graspkit: bash not found, the train_gpu_script_cpu test is not registered")
  endif()
endif()

# The IK bench harness behind `graspkit bench ik` (graspkit_bench, defined with the CLI).
if(TARGET graspkit_bench)
  graspkit_test_binary(bench_tests SOURCES
      bench/ik_bench_test.cpp
      bench/ik_json_test.cpp
    LIBS graspkit_bench)
endif()

# The LibTorch grasp detector: ops against direct references, shapes, checkpoints, a tiny overfit.
# The suite also tests the private LibTorch layer (src/nets/*.h), so it includes src/ and links torch.
if(GRASPKIT_HAS_NETS)
  # What the graspkit CLI sets with mallopt (apps/graspkit/main.cpp): keep freed memory, so that
  # training steps do not fault their activations in again.
  graspkit_test_binary(nets_tests SOURCES
      nets/compare_runs_test.cpp
      nets/config_letterbox_test.cpp
      nets/cornell_images_test.cpp
      nets/diagnose_test.cpp
      nets/distributed_test.cpp
      nets/fold_file_test.cpp
      nets/miss_detail_test.cpp
      nets/model_test.cpp
      nets/ops_test.cpp
      nets/shipped_model_test.cpp
      nets/test_time_augmentation_test.cpp
      nets/torchvision_weights_test.cpp
      nets/train_run_test.cpp
      nets/train_test.cpp
      nets/zoom_test.cpp
    LIBS graspkit::nets graspkit::data torch
    ENV "GLIBC_TUNABLES=glibc.malloc.trim_threshold=18446744073709551615:glibc.malloc.mmap_max=0:glibc.malloc.top_pad=268435456")
  target_include_directories(nets_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)

  # Data-parallel `graspkit train` (issue 26): ranks started as processes with the launcher's
  # environment, their checkpoints compared through the private checkpoint reader.
  graspkit_test_binary(distributed_cli_tests SOURCES
      cli/distributed_cli_test.cpp
    LIBS graspkit::nets torch opencv_imgcodecs opencv_imgproc
    ENV "OMP_WAIT_POLICY=PASSIVE")
  target_include_directories(distributed_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(distributed_cli_tests PRIVATE GRASPKIT_LAB_EXE="$<TARGET_FILE:graspkit-lab>")
  add_dependencies(distributed_cli_tests graspkit-lab)

  # The pipeline with a detector of the test's own: no model file, no training.
  graspkit_test_binary(pipeline_tests SOURCES
      pipeline/detect_run_test.cpp
      pipeline/evaluation_run_test.cpp
      pipeline/grasp_pipeline_test.cpp
      pipeline/image_demo_test.cpp
      pipeline/object_selection_test.cpp
      pipeline/pipeline_input_files_test.cpp
    LIBS graspkit::pipeline graspkit::vision opencv_imgproc)
endif()

# A consumer project built against the installed package (OMPL's tests/cmake_export habit).
add_test(NAME cmake_export_consumer
  COMMAND ${CMAKE_COMMAND}
    -DGRASPKIT_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/cmake_export
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cmake_export_work
    -DREADME=${PROJECT_SOURCE_DIR}/README.md
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/run.cmake)
set_tests_properties(cmake_export_consumer PROPERTIES TIMEOUT 600 LABELS slow)

# The MuJoCo simulation layer (its assets-dependent tests skip when ../shared is absent).
if(TARGET graspkit::sim)
  graspkit_test_binary(sim_tests SOURCES
      sim/calibration_views_test.cpp
      sim/experiments_test.cpp
      sim/grasp_trial_test.cpp
      sim/layout_test.cpp
      sim/object_set_test.cpp
      sim/trials_result_test.cpp
      sim/renderer_test.cpp
      sim/scene_test.cpp
    LIBS graspkit::sim)
  # Calibrating from the simulator's views against its truth (issue 15).
  if(TARGET graspkit::calibration_study AND TARGET graspkit::calibration)
    graspkit_test_binary(calibration_sim_tests SOURCES
        sim/calibration_end_to_end_test.cpp
      LIBS graspkit::calibration_study graspkit::sim_bridge graspkit::calibration)
  endif()
  # Synthetic scenes with simulation-verified labels, read back as a Cornell folder (issue 13).
  if(TARGET graspkit::synth AND TARGET graspkit::data)
    graspkit_test_binary(synth_tests SOURCES
        sim/synth_test.cpp
      LIBS graspkit::synth graspkit::data graspkit::config opencv_imgcodecs)
  endif()
  # Clutter removal (VGN/GIGA) and the step `graspkit demo` runs: stop conditions with scripted planners.
  if(TARGET graspkit::benchmarks)
    graspkit_test_binary(clutter_tests SOURCES
        sim/clutter_test.cpp
      LIBS graspkit::benchmarks)
    if(GRASPKIT_HAS_NETS)
      # The demo's simulated run and its object source, with the shipped model; sim trials' detector report.
      target_sources(clutter_tests PRIVATE sim/nets_frame_detector_test.cpp sim/simulated_demo_test.cpp)
    endif()
  endif()
endif()

# graspkit serve (issue 29): the server in process with a detector double (refusals, queue,
# deadlines, health, TLS), and the executables on loopback: serve with the shipped model,
# detect-remote against a local detect, signals, a corrupt model, and the Python client.
if(GRASPKIT_HAS_SERVE)
  graspkit_test_binary(serve_tests SOURCES
      serve/grasp_server_test.cpp
      serve/image_header_test.cpp
      serve/load_bench_cli_test.cpp
      serve/serve_cli_test.cpp
    LIBS graspkit::serve graspkit::vision graspkit::config gRPC::grpc++ opencv_imgcodecs
    ENV "OMP_WAIT_POLICY=PASSIVE")
  target_compile_definitions(serve_tests PRIVATE GRASPKIT_EXE="$<TARGET_FILE:graspkit>"
                                                 GRASPKIT_LAB_EXE="$<TARGET_FILE:graspkit-lab>")
  add_dependencies(serve_tests graspkit graspkit-lab)
  if(TARGET graspkit_python_stubs)
    add_dependencies(serve_tests graspkit_python_stubs)
  endif()
  if(GRASPKIT_GRPC_PYTHON_PLUGIN AND GRASPKIT_BASH)
    add_test(NAME serve_python_client
      COMMAND ${GRASPKIT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/serve/python_client_test.sh $<TARGET_FILE:graspkit>
              ${PROJECT_SOURCE_DIR}/clients/python ${PROJECT_BINARY_DIR}/clients/python)
    set_tests_properties(serve_python_client PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS slow
                         ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
  endif()
endif()
