cmake_minimum_required(VERSION 3.20)
# C is declared because PCL's config probes MPI for C.
project(unidiffgrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UNIDIFF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(UNIDIFF_WERROR "Treat warnings as errors" OFF)

# ---- dependencies (all through their CMake packages) -----------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(PCL REQUIRED COMPONENTS common io filters kdtree search features segmentation sample_consensus)
# The library uses OpenCV's core and imgproc; PNG files go through libpng
# (io/png.hpp: Debian's imgcodecs links ~130 more libraries, 0.1 s of every
# start). The tests write their fixtures with imgcodecs.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PNG REQUIRED)
find_package(Bullet REQUIRED)
find_package(urdfdom REQUIRED)
find_package(orocos_kdl REQUIRED)
# Debian ships two NLopt configs (C and C++); the C++ one defines NLopt::nlopt_cxx.
find_package(NLopt REQUIRED CONFIG HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Qhull REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Bullet's extras are plain libraries beside the core ones, not in BULLET_LIBRARIES.
find_library(BULLET_HACD_LIBRARY HACD REQUIRED)
find_library(BULLET_CONVEXDECOMPOSITION_LIBRARY ConvexDecomposition REQUIRED)

# ---- warnings ---------------------------------------------------------------
set(UNIDIFF_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                     -Wconversion -Wno-sign-conversion)
if(UNIDIFF_WERROR)
  list(APPEND UNIDIFF_WARNINGS -Werror)
endif()

if(UNIDIFF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen switches to its own aligned allocator under ASan (__SANITIZE_ADDRESS__),
  # while PCL's prebuilt libraries use plain malloc: points allocated in PCL and
  # freed here would then corrupt the heap. glibc's (and ASan's) malloc is 16-byte
  # aligned on x86_64, so keep Eigen on malloc as PCL does.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# ---- the runtime library ----------------------------------------------------
# Sources follow the pipeline stages: cpp/src/<stage>/*.cpp, headers in
# cpp/include/unidiff/<stage>/*.hpp (one concept per header).
file(GLOB_RECURSE UNIDIFF_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
add_library(unidiff ${UNIDIFF_SOURCES})
target_include_directories(unidiff PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
# Third-party headers are SYSTEM so that their warnings do not drown ours.
target_include_directories(unidiff SYSTEM PUBLIC
  ${PCL_INCLUDE_DIRS} ${BULLET_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS} ${orocos_kdl_INCLUDE_DIRS})
target_compile_definitions(unidiff PUBLIC ${PCL_DEFINITIONS}
  UNIDIFF_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
target_compile_options(unidiff PRIVATE ${UNIDIFF_WARNINGS})
target_link_libraries(unidiff PUBLIC
  Eigen3::Eigen fcl ${PCL_LIBRARIES} opencv_core opencv_imgproc PNG::PNG
  ${BULLET_LIBRARIES} ${BULLET_HACD_LIBRARY} ${BULLET_CONVEXDECOMPOSITION_LIBRARY}
  ${urdfdom_LIBRARIES} ${orocos_kdl_LIBRARIES} NLopt::nlopt_cxx
  nlohmann_json::nlohmann_json CLI11::CLI11 Qhull::qhull_r Threads::Threads OpenMP::OpenMP_CXX)
set_target_properties(unidiff PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- thin programs ----------------------------------------------------------
foreach(app unidiff_grasp unidiff_bench unidiff_label unidiff_sim)
  add_executable(${app} cpp/apps/${app}.cpp)
  target_link_libraries(${app} PRIVATE unidiff)
  target_compile_options(${app} PRIVATE ${UNIDIFF_WARNINGS})
endforeach()

# ---- tests ------------------------------------------------------------------
enable_testing()
include(GoogleTest)
file(GLOB UNIDIFF_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/support/*.cpp)
add_library(unidiff_test_support STATIC ${UNIDIFF_TEST_SUPPORT})
target_include_directories(unidiff_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp)
target_link_libraries(unidiff_test_support PUBLIC unidiff GTest::gtest opencv_imgcodecs)
target_compile_options(unidiff_test_support PRIVATE ${UNIDIFF_WARNINGS})
target_compile_definitions(unidiff_test_support PUBLIC
  UNIDIFF_GRASP_EXE="$<TARGET_FILE:unidiff_grasp>"
  UNIDIFF_SIM_EXE="$<TARGET_FILE:unidiff_sim>"
  UNIDIFF_BENCH_EXE="$<TARGET_FILE:unidiff_bench>"
  UNIDIFF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests/data"
  UNIDIFF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

file(GLOB UNIDIFF_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/test_*.cpp)
foreach(test_src ${UNIDIFF_TESTS})
  get_filename_component(test_name ${test_src} NAME_WE)
  add_executable(${test_name} ${test_src})
  target_link_libraries(${test_name} PRIVATE unidiff_test_support GTest::gtest_main)
  target_compile_options(${test_name} PRIVATE ${UNIDIFF_WARNINGS})
  add_dependencies(${test_name} unidiff_grasp unidiff_sim unidiff_bench)
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60)
endforeach()

# The single-arm pipeline's floors on 140 procedural scenes (issue 5): the
# scenes come from the Python world generator, so this test runs pytest in
# the virtual environment scripts/setup.sh makes, on this build's binary.
# About 6 minutes on 2 cores, alone; left out of the sanitizer run (-LE pipeline).
add_test(NAME PipelineFloors.TwentyScenesPerSingleArmCategory
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python -m pytest -q -s -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/python/tests/test_pipeline_floors.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(PipelineFloors.TwentyScenesPerSingleArmCategory PROPERTIES
  LABELS pipeline RUN_SERIAL TRUE TIMEOUT 1800
  ENVIRONMENT "UNIDIFF_GRASP_EXE=$<TARGET_FILE:unidiff_grasp>")
