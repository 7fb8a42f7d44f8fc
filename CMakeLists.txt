cmake_minimum_required(VERSION 3.16)
project(uav_fusion_nav LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Warnings are errors on our own targets only (not on third-party headers, included as SYSTEM).
set(UFN_WARNINGS -Wall -Wextra -Werror)

# Python used for the trainer tests (the venv made by catkin_ws_setup.sh); Debian's python otherwise.
set(UFN_VENV_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python that runs the trainer's pytest suite")

find_package(catkin REQUIRED COMPONENTS
  roscpp nodelet pluginlib std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs rosgraph_msgs
  tf2 tf2_ros tf2_eigen tf2_geometry_msgs tf2_sensor_msgs message_filters pcl_conversions cv_bridge
  roslib diagnostic_updater diagnostic_msgs message_generation)
find_package(Eigen3 REQUIRED)
find_package(PCL REQUIRED COMPONENTS common filters)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(octomap REQUIRED)
find_package(Torch REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

add_message_files(FILES
  RewardTerms.msg EpisodeStatus.msg DepthFeatures.msg DecisionStats.msg SafetyStatus.msg
  ObstacleState.msg ObstacleStates.msg)
add_service_files(FILES ResetEpisode.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES uav_fusion_nav_core uav_fusion_nav_ros uav_fusion_nav_nodelets
  CATKIN_DEPENDS roscpp nodelet pluginlib std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs
                 rosgraph_msgs tf2 tf2_ros message_filters diagnostic_updater diagnostic_msgs
                 message_runtime
  DEPENDS OCTOMAP)

# ---------------------------------------------------------------------------------------------------
# The ROS-free core. The check below fails the build when any core file includes a ROS header.
add_custom_target(uav_fusion_nav_core_ros_free_check ALL
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_core_ros_free.cmake
  COMMENT "Checking that the core includes no ROS header"
  VERBATIM)

add_library(uav_fusion_nav_core
  src/core/apf_planner.cpp
  src/core/batch_simulator.cpp
  src/core/config_error.cpp
  src/core/decider.cpp
  src/core/depth_preprocessor.cpp
  src/core/disturbances.cpp
  src/core/dwa_planner.cpp
  src/core/episode_summary.cpp
  src/core/geometry.cpp
  src/core/goal_guide.cpp
  src/core/grid_path.cpp
  src/core/lidar_downsampler.cpp
  src/core/obstacle_motion.cpp
  src/core/observation.cpp
  src/core/oracle_planner.cpp
  src/core/planner.cpp
  src/core/ray_caster.cpp
  src/core/safety_checker.cpp
  src/core/scan_motion.cpp
  src/core/reward.cpp
  src/core/scenario.cpp
  src/core/sensor_schedule.cpp
  src/core/sensors.cpp
  src/core/simulator.cpp
  src/core/torch_model.cpp
  src/core/uav_world.cpp
  src/core/yaml_reader.cpp
)
add_dependencies(uav_fusion_nav_core uav_fusion_nav_core_ros_free_check)
target_include_directories(uav_fusion_nav_core PUBLIC include)
target_include_directories(uav_fusion_nav_core SYSTEM PUBLIC
  ${EIGEN3_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(uav_fusion_nav_core PUBLIC ${PCL_DEFINITIONS} dDOUBLE)
target_compile_options(uav_fusion_nav_core PRIVATE ${UFN_WARNINGS})
target_link_libraries(uav_fusion_nav_core PUBLIC
  ${PCL_LIBRARIES} ${OpenCV_LIBS} ${OCTOMAP_LIBRARIES} ${TORCH_LIBRARIES} PkgConfig::ODE
  yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)

# ---------------------------------------------------------------------------------------------------
# The ROS side: what the nodelets share (message conversions and validation, the input guard,
# parameters, the /diagnostics status), then the thin nodelets over the core. The shared part is its own library so that its
# gtest links it without the nodelet plugins.
add_library(uav_fusion_nav_ros
  src/nodelets/conversions.cpp
  src/nodelets/health.cpp
  src/nodelets/input_guard.cpp
  src/nodelets/params.cpp
  src/nodelets/parameter_reference.cpp
  src/nodelets/trace.cpp
  src/nodelets/validation.cpp
)
add_dependencies(uav_fusion_nav_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
target_include_directories(uav_fusion_nav_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_compile_options(uav_fusion_nav_ros PRIVATE ${UFN_WARNINGS})
target_link_libraries(uav_fusion_nav_ros PUBLIC uav_fusion_nav_core ${catkin_LIBRARIES})

add_library(uav_fusion_nav_nodelets
  src/nodelets/decision_nodelet.cpp
  src/nodelets/depth_encoder_nodelet.cpp
  src/nodelets/lidar_downsample_nodelet.cpp
  src/nodelets/planner_nodelet.cpp
  src/nodelets/policy_nodelet.cpp
  src/nodelets/safety_filter_nodelet.cpp
  src/nodelets/sim_nodelet.cpp
)
add_dependencies(uav_fusion_nav_nodelets ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
target_include_directories(uav_fusion_nav_nodelets SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_compile_options(uav_fusion_nav_nodelets PRIVATE ${UFN_WARNINGS})
target_link_libraries(uav_fusion_nav_nodelets PUBLIC uav_fusion_nav_ros)

# docs/parameters.md: `rosrun uav_fusion_nav print_parameters > docs/parameters.md`
add_executable(print_parameters src/tools/print_parameters.cpp)
target_compile_options(print_parameters PRIVATE ${UFN_WARNINGS})
target_link_libraries(print_parameters uav_fusion_nav_ros)

# ---------------------------------------------------------------------------------------------------
# Python bindings: `import uav_fusion_nav_sim` once the workspace is sourced.
pybind11_add_module(uav_fusion_nav_sim MODULE src/python/module.cpp)
target_compile_options(uav_fusion_nav_sim PRIVATE ${UFN_WARNINGS})
target_link_libraries(uav_fusion_nav_sim PRIVATE uav_fusion_nav_core)
set_target_properties(uav_fusion_nav_sim PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_PYTHON_DESTINATION})
install(TARGETS uav_fusion_nav_sim LIBRARY DESTINATION ${CATKIN_GLOBAL_PYTHON_DESTINATION})

# ---------------------------------------------------------------------------------------------------
# Benchmarks (bench/): built with the package, never run as tests.
add_executable(bench_sim_throughput bench/sim_throughput.cpp)
target_compile_options(bench_sim_throughput PRIVATE ${UFN_WARNINGS})
target_compile_definitions(bench_sim_throughput PRIVATE UFN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_sim_throughput uav_fusion_nav_core)
add_executable(bench_safety_filter bench/safety_filter.cpp)
target_compile_options(bench_safety_filter PRIVATE ${UFN_WARNINGS})
target_compile_definitions(bench_safety_filter PRIVATE UFN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_safety_filter uav_fusion_nav_core)
add_executable(bench_goal_guide bench/goal_guide.cpp)
target_compile_options(bench_goal_guide PRIVATE ${UFN_WARNINGS})
target_compile_definitions(bench_goal_guide PRIVATE UFN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_goal_guide uav_fusion_nav_core)
add_executable(bench_decision_latency bench/decision_latency.cpp)
target_compile_options(bench_decision_latency PRIVATE ${UFN_WARNINGS})
target_link_libraries(bench_decision_latency uav_fusion_nav_core)

install(TARGETS uav_fusion_nav_core uav_fusion_nav_ros uav_fusion_nav_nodelets print_parameters
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch config scenarios models DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---------------------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(test_core
    test/core/test_config_error.cpp
    test/core/test_decider.cpp
    test/core/test_depth_preprocessor.cpp
    test/core/test_geometry.cpp
    test/core/test_goal_guide.cpp
    test/core/test_lidar_downsampler.cpp
    test/core/test_oracle.cpp
    test/core/test_perception.cpp
    test/core/test_planners.cpp
    test/core/test_ray_caster.cpp
    test/core/test_rng.cpp
    test/core/test_safety_checker.cpp
    test/core/test_scan_motion.cpp
    test/core/test_scenario.cpp
    test/core/test_sensor_schedule.cpp
    test/core/test_sensors_reward.cpp
    test/core/test_simulator.cpp
    test/core/test_torch_model.cpp
    test/core/test_uav_world.cpp
    test/core/test_world_outside.cpp
    test/core/test_yaml_reader.cpp)
  target_compile_options(test_core PRIVATE ${UFN_WARNINGS})
  target_compile_definitions(test_core PRIVATE UFN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_core uav_fusion_nav_core gtest_main)

  # Small models exported through the trainer's real export path, for the LibTorch tests.
  set(UFN_TEST_MODELS ${CMAKE_CURRENT_BINARY_DIR}/test_models)
  # The export writes the manifest's observation sections through the C++ bindings (built here);
  # this tree's trainer first, whichever checkout the venv's editable install points at.
  add_custom_command(OUTPUT ${UFN_TEST_MODELS}/stamp
    COMMAND ${CMAKE_COMMAND} -E env
            "PYTHONPATH=${PROJECT_SOURCE_DIR}/trainer:${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_PYTHON_DESTINATION}:$ENV{PYTHONPATH}"
            ${UFN_VENV_PYTHON} ${PROJECT_SOURCE_DIR}/test/data/make_test_models.py ${UFN_TEST_MODELS}
    DEPENDS test/data/make_test_models.py trainer/uav_fusion_nav_trainer/networks.py
            trainer/uav_fusion_nav_trainer/export.py config/sim.yaml uav_fusion_nav_sim
    COMMENT "Exporting small test models with the trainer")
  add_custom_target(uav_fusion_nav_test_models DEPENDS ${UFN_TEST_MODELS}/stamp)
  add_dependencies(test_core uav_fusion_nav_test_models)
  target_compile_definitions(test_core PRIVATE UFN_TEST_MODELS="${UFN_TEST_MODELS}")

  # The ROS side's unit tests (validators, input guard): gtest, no roscore.
  catkin_add_gtest(test_ros_conversions test/ros/test_conversions.cpp test/ros/test_health.cpp
    test/ros/test_nodelet_params.cpp)
  target_compile_options(test_ros_conversions PRIVATE ${UFN_WARNINGS})
  target_compile_definitions(test_ros_conversions PRIVATE UFN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_ros_conversions uav_fusion_nav_ros gtest_main)

  add_rostest(test/ros/lidar_downsample_nodelet.test)
  add_rostest(test/ros/sim.test)
  add_rostest(test/ros/sim_world.test)
  add_rostest(test/ros/invalid_parameters.test)
  add_rostest(test/ros/apf_planner_nodelet.test)
  add_rostest(test/ros/dwa_planner_nodelet.test)
  add_rostest(test/ros/safety_filter_nodelet.test)
  add_rostest(test/ros/navigation.test ARGS model_dir:=${UFN_TEST_MODELS}/fusion
              DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/depth_encoder_nodelet.test ARGS model_dir:=${UFN_TEST_MODELS}/fusion
              DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/policy_nodelet.test ARGS model_dir:=${UFN_TEST_MODELS}/fusion
              DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/policy_timer.test ARGS model_dir:=${UFN_TEST_MODELS}/fusion
              DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/policy_episode_sync.test ARGS model_dir:=${UFN_TEST_MODELS}/fusion
              DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/policy_lidar_history.test ARGS model_dir:=${UFN_TEST_MODELS}/lidar_history
              DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/policy_lidar_history_no_sync.test
              ARGS model_dir:=${UFN_TEST_MODELS}/lidar_history DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/policy_lidar_history_timer.test
              ARGS model_dir:=${UFN_TEST_MODELS}/lidar_history DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/sim_navigation.test ARGS model_dir:=${UFN_TEST_MODELS}/fusion
              DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/bad_input.test ARGS model_dir:=${UFN_TEST_MODELS}/fusion
              DEPENDENCIES uav_fusion_nav_test_models)
  add_rostest(test/ros/diagnostics.test)
  add_rostest(test/ros/sim_free.test)
  add_rostest(test/ros/sim_rates.test)

  # The trainer's pytest suite, run with the venv's Python; catkin's wrapper writes a failure result
  # if pytest leaves none, and catkin_test_results counts it with every other suite.
  catkin_run_tests_target("pytest" "trainer" "pytest-trainer.xml"
    COMMAND "${UFN_VENV_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/trainer/tests --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest-trainer.xml"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/trainer
    DEPENDENCIES uav_fusion_nav_sim)
endif()
