cmake_minimum_required(VERSION 3.18)
project(biped_pin_native LANGUAGES C CXX)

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

# One module of pure numerics (no Pinocchio). Every multiply and add is rounded on its
# own, as numpy does: no fused multiply-add, so a compiled path and its Python reference
# perform the same floating-point operations.
function(biped_pin_module name source)
  nanobind_add_module(${name} NB_STATIC NOMINSIZE ${source})
  target_compile_options(${name} PRIVATE -ffp-contract=off)
  install(TARGETS ${name} LIBRARY DESTINATION biped_pin_native)
endfunction()

# One module on libpinocchio. At run time libpinocchio is the one `import pinocchio`
# loaded, found by its soname; the rpath points at the wheel's prefix next to this
# package for a direct import. The module records the pin version it was built against.
function(biped_pin_pinocchio_module name source)
  biped_pin_module(${name} ${source})
  target_link_libraries(${name} PRIVATE pinocchio::pinocchio ${ARGN})
  target_compile_definitions(${name} PRIVATE BIPED_PIN_PIN_VERSION="${pinocchio_VERSION}")
  set_target_properties(${name} PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
endfunction()

biped_pin_pinocchio_module(welded src/loop.cpp)  # the welded plant's loop, a log's kinematics
biped_pin_module(cogplan src/plan.cpp)  # the CoG plan (biped_pin.planners imports it)
biped_pin_module(rates src/rates.cpp)  # the thesis robot's joint rates (biped_pin.kinematics imports it)
biped_pin_pinocchio_module(ik src/ik.cpp)  # damped-least-squares IK over a floating plan's samples

# The constrained plant. Its double-support split is the QP the Python reference solves
# with DAQP through qpsolvers; here the same DAQP release, built from its sources on PyPI.
include(FetchContent)
set(BIPED_PIN_DAQP_VERSION "0.11.0")
FetchContent_Declare(daqp
  URL "https://files.pythonhosted.org/packages/c2/5d/6ae925a74c02e68a1356a49261dc42af98fa1cda75c16428e49cb7b1f0f9/daqp-0.11.0.tar.gz"
  URL_HASH SHA256=2f27baf18d2acca14186498e651b34e0bed455627e777d3fd8ba655e7e40f920
  DOWNLOAD_EXTRACT_TIMESTAMP TRUE)
FetchContent_GetProperties(daqp)
if(NOT daqp_POPULATED)
  FetchContent_Populate(daqp)  # sources only: the sdist's own build is the Python one
endif()
file(GLOB DAQP_SOURCES "${daqp_SOURCE_DIR}/csrc/src/*.c")
add_library(daqp_c STATIC ${DAQP_SOURCES})
target_include_directories(daqp_c PUBLIC "${daqp_SOURCE_DIR}/csrc/include")
# The flags of the daqp wheel's own build (its setup.py).
target_compile_options(daqp_c PRIVATE -O3 -fassociative-math -fno-signed-zeros -fno-trapping-math)
set_target_properties(daqp_c PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)

biped_pin_pinocchio_module(constrained src/constrained.cpp daqp_c)
target_compile_definitions(constrained PRIVATE BIPED_PIN_DAQP_VERSION="${BIPED_PIN_DAQP_VERSION}")

# The MuJoCo contact plant, on the `mujoco` wheel's C API (its headers and libmujoco, the
# library `import mujoco` loads, found by its soname next to that package at run time).
# Built only where the wheel is installed.
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import mujoco, os; print(os.path.dirname(mujoco.__file__))"
                OUTPUT_VARIABLE MUJOCO_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE MUJOCO_RESULT ERROR_QUIET)
file(GLOB MUJOCO_LIBRARY "${MUJOCO_DIR}/libmujoco.so.*")
if(MUJOCO_RESULT EQUAL 0 AND MUJOCO_LIBRARY AND EXISTS "${MUJOCO_DIR}/include/mujoco/mujoco.h")
  list(GET MUJOCO_LIBRARY 0 MUJOCO_LIBRARY)
  biped_pin_pinocchio_module(contact3d src/contact3d.cpp daqp_c "${MUJOCO_LIBRARY}")
  target_include_directories(contact3d PRIVATE "${MUJOCO_DIR}/include")
  target_compile_definitions(contact3d PRIVATE BIPED_PIN_DAQP_VERSION="${BIPED_PIN_DAQP_VERSION}")
  set_target_properties(contact3d PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../mujoco")
  # The thesis robot's contact plant (its four laws and motors; no QP).
  biped_pin_pinocchio_module(contactplanar src/contact_planar.cpp "${MUJOCO_LIBRARY}")
  target_include_directories(contactplanar PRIVATE "${MUJOCO_DIR}/include")
  set_target_properties(contactplanar PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib;$ORIGIN/../mujoco")
else()
  message(WARNING "no mujoco wheel with its C API in this environment: the compiled contact plant is not built")
endif()
