cmake_minimum_required(VERSION 3.18)
project(biped_pin_native LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)

# The pin wheel's CMake config (and Eigen's, urdfdom's, Boost's) live under the
# prefix that `python -m cmeel cmake` prints.
execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
                OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE CMEEL_RESULT)
if(NOT CMEEL_RESULT EQUAL 0)
  message(FATAL_ERROR "`python -m cmeel cmake` failed: install cmeel and pin in the build environment")
endif()
list(APPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")

find_package(pinocchio REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(welded NB_STATIC NOMINSIZE src/loop.cpp)
target_link_libraries(welded PRIVATE pinocchio::pinocchio)
# Every multiply and add rounded on its own, as numpy does: no fused multiply-add, so the
# compiled loop and the Python reference perform the same floating-point operations.
target_compile_options(welded PRIVATE -ffp-contract=off)
target_compile_definitions(welded PRIVATE BIPED_PIN_PIN_VERSION="${pinocchio_VERSION}")
# At run time libpinocchio is the one `import pinocchio` loaded, found by its soname;
# the rpath points at the wheel's prefix next to this package for a direct import.
set_target_properties(welded PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS welded LIBRARY DESTINATION biped_pin_native)

# The CoG plan: pure numerics, no Pinocchio (biped_pin.planners imports it).
nanobind_add_module(cogplan NB_STATIC NOMINSIZE src/plan.cpp)
target_compile_options(cogplan PRIVATE -ffp-contract=off)
install(TARGETS cogplan LIBRARY DESTINATION biped_pin_native)
