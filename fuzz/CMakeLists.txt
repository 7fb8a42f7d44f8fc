# libFuzzer targets of uav_fusion_nav, built apart from catkin with clang and AddressSanitizer +
# UndefinedBehaviorSanitizer (scripts/run_fuzz.sh configures and runs them; docs/nodelets.md,
# "Fuzzing"). The few project sources each target needs are compiled here with the sanitizers; the
# catkin build is not involved, except that the generated message headers come from its devel space
# (UFN_DEVEL_INCLUDE).
cmake_minimum_required(VERSION 3.16)
project(uav_fusion_nav_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang++ (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(UFN_DEVEL_INCLUDE "" CACHE PATH "devel/include of the catkin workspace (generated messages)")
if(NOT EXISTS "${UFN_DEVEL_INCLUDE}/uav_fusion_nav/DepthFeatures.h")
  message(FATAL_ERROR "UFN_DEVEL_INCLUDE='${UFN_DEVEL_INCLUDE}' has no uav_fusion_nav/DepthFeatures.h: build the catkin package first")
endif()
get_filename_component(ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

# Sanitizers on our code; -fsanitize=fuzzer-no-link for the objects shared between targets.
set(SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined
        -fno-omit-frame-pointer -g -O1)
add_compile_options(${SAN} -Wall -Wextra -Werror)
add_link_options(-fsanitize=address,undefined)

find_package(Eigen3 REQUIRED)
find_package(PCL REQUIRED COMPONENTS common filters)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(octomap REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

set(SYSTEM_INCLUDES ${EIGEN3_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS}
                    ${OCTOMAP_INCLUDE_DIRS} ${UFN_DEVEL_INCLUDE})

# The project sources under test (and what they call), as one sanitized static library: each target
# links only the objects it uses.
add_library(ufn_fuzz_core STATIC
  ${ROOT}/src/core/config_error.cpp
  ${ROOT}/src/core/depth_preprocessor.cpp
  ${ROOT}/src/core/disturbances.cpp
  ${ROOT}/src/core/geometry.cpp
  ${ROOT}/src/core/goal_guide.cpp
  ${ROOT}/src/core/grid_path.cpp
  ${ROOT}/src/core/lidar_downsampler.cpp
  ${ROOT}/src/core/observation.cpp
  ${ROOT}/src/core/obstacle_motion.cpp
  ${ROOT}/src/core/ray_caster.cpp
  ${ROOT}/src/core/reward.cpp
  ${ROOT}/src/core/scenario.cpp
  ${ROOT}/src/core/sensors.cpp
  ${ROOT}/src/core/simulator.cpp
  ${ROOT}/src/core/uav_world.cpp
  ${ROOT}/src/core/yaml_reader.cpp
  ${ROOT}/src/nodelets/conversions.cpp
  ${ROOT}/src/nodelets/validation.cpp
)
target_compile_options(ufn_fuzz_core PRIVATE -fsanitize=fuzzer-no-link)
target_include_directories(ufn_fuzz_core PUBLIC ${ROOT}/include)
target_include_directories(ufn_fuzz_core SYSTEM PUBLIC ${SYSTEM_INCLUDES})
target_compile_definitions(ufn_fuzz_core PUBLIC ${PCL_DEFINITIONS} dDOUBLE)
target_link_libraries(ufn_fuzz_core PUBLIC
  ${PCL_LIBRARIES} ${OpenCV_LIBS} ${OCTOMAP_LIBRARIES} PkgConfig::ODE yaml-cpp
  nlohmann_json::nlohmann_json Threads::Threads rostime roscpp_serialization cpp_common)

function(ufn_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ufn_fuzz_core)
endfunction()

ufn_fuzzer(fuzz_pointcloud)
ufn_fuzzer(fuzz_image)
target_link_libraries(fuzz_image PRIVATE cv_bridge)
ufn_fuzzer(fuzz_scenario)
ufn_fuzzer(fuzz_sim_config)

# The manifest reader lives in torch_model.cpp beside the TorchScript wrapper, so that file is
# compiled (with the sanitizers) and LibTorch is linked; only ModelManifest::load runs.
find_package(Torch QUIET)
if(Torch_FOUND)
  ufn_fuzzer(fuzz_manifest ${ROOT}/src/core/torch_model.cpp)
  target_link_libraries(fuzz_manifest PRIVATE ${TORCH_LIBRARIES})
  target_include_directories(fuzz_manifest SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
else()
  message(WARNING "LibTorch not found: fuzz_manifest is not built")
endif()
