cmake_minimum_required(VERSION 3.18)
project(facet VERSION 0.1 LANGUAGES CXX)

option(FACET_BUILD_TESTS "Build the Catch2 test program" ON)
# Bad-input builds (scripts/sanitize.sh, scripts/fuzz.sh): AddressSanitizer and
# UndefinedBehaviorSanitizer on everything; FACET_FUZZ (clang) adds the libFuzzer targets.
option(FACET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FACET_FUZZ "Build the libFuzzer targets (tests/fuzz; clang only)" OFF)
# The Python module (python/: pybind11 and numpy from Debian); not in the sanitized builds,
# whose runtime a Python process does not load.
if(FACET_SANITIZE OR FACET_FUZZ)
  set(FACET_PYTHON_DEFAULT OFF)
else()
  set(FACET_PYTHON_DEFAULT ON)
endif()
option(FACET_PYTHON "Build the Python module (import facet; python/)" ${FACET_PYTHON_DEFAULT})
if(FACET_SANITIZE OR FACET_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FACET_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Release: -O3 with NDEBUG (Eigen's assertions off where speed is measured; Debug keeps
# them). -O3 measured faster than -O2 on the development machine: facet bench hopper on the
# settled dice packing 0.833 against 0.852 ms/step (one thread), 1.91 against 1.99 for the
# first implementation; facet bench spheres 0.139 against 0.146; the same state hashes.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(PkgConfig REQUIRED)
# bullet-float64.pc gives the double-precision libraries and -DBT_USE_DOUBLE_PRECISION;
# CMake's own FindBullet would silently pick the float build.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# The step's parallel loops run on a pool of std::threads (core/thread_pool.h).
find_package(Threads REQUIRED)
# Convex hulls of particle meshes (geometry/hull.cpp): Qhull's reentrant C library.
find_package(Qhull REQUIRED CONFIG)

# The libraries go into the Python module too: position-independent code, without semantic
# interposition, so that calls inside the libraries are bound (and inlined) as in an executable.
if(FACET_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

set(FACET_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

# The physics: geometry at the bottom; collision and contact laws see geometry and plain
# records; the core step composes them (README, Layout). Bullet is private to it.
add_library(facet_core STATIC
  src/geometry/hull.cpp
  src/geometry/polyhedron.cpp
  src/geometry/mass_properties.cpp
  src/geometry/dice.cpp
  src/geometry/shape.cpp
  src/geometry/hopper.cpp
  src/integrate/integrator.cpp
  src/collision/exact_manifold.cpp
  src/collision/sphere_contacts.cpp
  src/collision/patch.cpp
  src/collision/overlap.cpp
  src/collision/collision_world.cpp
  src/contact/materials.cpp
  src/contact/laws.cpp
  src/contact/restitution.cpp
  src/contact/twist.cpp
  src/contact/volume_law.cpp
  src/core/model.cpp
  src/core/state.cpp
  src/core/bodies.cpp
  src/core/profile.cpp
  src/core/threads.cpp
  src/core/thread_pool.cpp
  src/core/workspace.cpp
  src/core/simulator.cpp
  src/core/step/wall_motion.cpp
  src/core/step/kick.cpp
  src/core/step/drift.cpp
  src/core/step/collide.cpp
  src/core/step/contact_forces.cpp
  src/core/step/body_forces.cpp
  src/core/step/guards.cpp
)
target_include_directories(facet_core PUBLIC src)
target_link_libraries(facet_core PUBLIC Eigen3::Eigen PRIVATE PkgConfig::BULLET Threads::Threads
                                         Qhull::qhull_r)
target_compile_options(facet_core PRIVATE ${FACET_WARNINGS})

# Above the core: shapes from files (assimp), scene files (toml++), the run's stages and
# observers, the output writers.
add_library(facet_scene STATIC
  src/shapes/mesh_io.cpp
  src/shapes/library.cpp
  src/io/files.cpp
  src/io/snapshot.cpp
  src/io/output_folder.cpp
  src/io/vtp.cpp
  src/scene/scene.cpp
  src/scene/reader.cpp
  src/scene/read_tables.cpp
  src/scene/build.cpp
  src/run/result.cpp
  src/run/measure.cpp
  src/run/fill.cpp
  src/run/settle.cpp
  src/run/discharge_counter.cpp
  src/run/packing.cpp
  src/run/describe.cpp
  src/run/summary.cpp
  src/run/checkpoint.cpp
  src/run/runner.cpp
)
target_link_libraries(facet_scene PUBLIC facet_core PRIVATE PkgConfig::ASSIMP PkgConfig::TOMLPP)
target_compile_options(facet_scene PRIVATE ${FACET_WARNINGS})

# Benchmark fixtures and Bullet's own dynamics (the baseline): outside the core.
add_library(facet_bench STATIC src/bench/scenarios.cpp src/bench/bullet_dynamics.cpp
                        src/bench/tessellations.cpp)
target_link_libraries(facet_bench PUBLIC facet_scene PRIVATE PkgConfig::BULLET)
# The seed materials come from the study's scene files in the source tree.
target_compile_definitions(facet_bench PRIVATE FACET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(facet_bench PRIVATE ${FACET_WARNINGS})

option(FACET_RENDER "Build the OSMesa renderer (render/) and the facet render command" ON)
if(FACET_RENDER)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
  add_library(facet_render STATIC render/image.cpp render/renderer.cpp render/movie.cpp
              render/compare.cpp render/recorder.cpp)
  target_include_directories(facet_render PUBLIC render)
  target_link_libraries(facet_render PUBLIC facet_scene PRIVATE PkgConfig::OSMESA PkgConfig::LIBPNG)
  target_compile_options(facet_render PRIVATE ${FACET_WARNINGS})
endif()

add_executable(facet src/cli/main.cpp src/cli/bench.cpp src/cli/shapes_cmd.cpp src/cli/run_cmd.cpp)
target_link_libraries(facet PRIVATE facet_scene facet_bench)
# The command line is parsed with CLI11 (header only, Debian's libcli11-dev).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
target_include_directories(facet PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_BINARY_DIR}/generated)
# facet --version prints the git commit it was built from, read at every build.
add_custom_target(facet_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/generated/facet_git_commit.h -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/facet_git_commit.h
  COMMENT "facet: the git commit for --version")
add_dependencies(facet facet_git_commit)
target_compile_definitions(facet PRIVATE FACET_VERSION="${PROJECT_VERSION}")
if(FACET_RENDER)
  target_sources(facet PRIVATE src/cli/render_cmd.cpp)
  target_link_libraries(facet PRIVATE facet_render)
  target_compile_definitions(facet PRIVATE FACET_HAVE_RENDER)
endif()
target_compile_options(facet PRIVATE ${FACET_WARNINGS})

if(FACET_PYTHON)
  # Debian's interpreter, which has numpy, pytest and the module's ABI (not another python3
  # found first on PATH).
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  # build/python/facet: the package (python/facet/*.py) with its compiled core _facet.
  pybind11_add_module(_facet NO_EXTRAS python/facet_module.cpp)
  target_link_libraries(_facet PRIVATE facet_scene)
  target_compile_options(_facet PRIVATE ${FACET_WARNINGS})
  set_target_properties(_facet PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/facet)
  file(GLOB FACET_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/python/facet/*.py)
  foreach(py ${FACET_PY_SOURCES})
    get_filename_component(name ${py} NAME)
    configure_file(${py} ${CMAKE_BINARY_DIR}/python/facet/${name} COPYONLY)
  endforeach()
endif()

if(FACET_FUZZ)
  # Each target reads one input as a file and must end in an error or a result, never a
  # crash, a hang or a sanitizer report.
  foreach(target scene mesh snapshot)
    add_executable(fuzz_${target} tests/fuzz/fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE facet_scene)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(fuzz_${target} PRIVATE FACET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
endif()

if(FACET_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
  file(GLOB FACET_TEST_SOURCES CONFIGURE_DEPENDS tests/test_*.cpp)
  if(NOT FACET_RENDER)
    list(FILTER FACET_TEST_SOURCES EXCLUDE REGEX "test_render\\.cpp$")
  endif()
  add_executable(facet_tests
    tests/main.cpp
    ${FACET_TEST_SOURCES}
  )
  target_link_libraries(facet_tests PRIVATE facet_scene facet_bench Catch2::Catch2 PkgConfig::BULLET)
  if(FACET_RENDER)
    target_link_libraries(facet_tests PRIVATE facet_render)
  endif()
  target_compile_options(facet_tests PRIVATE ${FACET_WARNINGS})
  # Tests read the checked-in shape library and write scratch files under the build tree.
  target_compile_definitions(facet_tests PRIVATE FACET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             FACET_SCRATCH_DIR="${CMAKE_BINARY_DIR}/test-scratch")
  include(Catch)
  # ctest runs tests side by side (-j2): each uses one thread (core/threads.h) unless it asks
  # for a count itself, as the thread-count tests do.
  catch_discover_tests(facet_tests PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")

  # The command line under bad input: SIGTERM, folder locks and replacement, --quiet,
  # render --size (tests/cli_bad_input.sh; about 10 s).
  add_test(NAME cli_bad_input
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/cli_bad_input.sh $<TARGET_FILE:facet>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch)

  # ParaView's files read back by VTK's own readers against the snapshots, and the contact
  # network's forces at rest against kn times the overlap (tests/paraview_files.py; 3 s).
  add_test(NAME paraview_files_read_back_by_vtk
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/paraview_files.py
                   $<TARGET_FILE:facet> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch)

  # The Python module, each binding against the command line's run of the same scene and
  # against closed forms (tests/python, pytest; about 3 s).
  if(FACET_PYTHON)
    add_test(NAME python_module
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_SOURCE_DIR}/tests/python)
    set_tests_properties(python_module PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FACET=$<TARGET_FILE:facet>;FACET_SOURCE=${CMAKE_SOURCE_DIR};FACET_SCRATCH=${CMAKE_BINARY_DIR}/test-scratch;OMP_NUM_THREADS=1")
  endif()

  # The conical hopper's mesh (scripts/cone_hopper_mesh.py) read back by VTK and imported by
  # facet in millimetres: a sphere rests where the facets' planes hold it (3 s).
  add_test(NAME cone_hopper_mesh_written_and_imported
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/cone_hopper_mesh.py
                   $<TARGET_FILE:facet> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch)

  # ParaView opens a run's time series with scripts/paraview_view.py (pvbatch, headless in
  # Xvfb; Debian's paraview, python3-paraview and xvfb): snapshots at their times, colours over
  # the files' ranges (tests/paraview_script.py; about 10 s).
  find_program(FACET_PVBATCH pvbatch)
  find_program(FACET_XVFB_RUN xvfb-run)
  if(FACET_PVBATCH AND FACET_XVFB_RUN)
    add_test(NAME paraview_opens_the_time_series
             COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/paraview_script.py
                     $<TARGET_FILE:facet> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch)
    # Alone: beside other tests on a loaded 2-core machine pvbatch's window creation in Xvfb
    # aborted in all three tries (twice on 2026-12-17); run by itself it passed each time.
    set_tests_properties(paraview_opens_the_time_series PROPERTIES RUN_SERIAL TRUE)
  else()
    message(WARNING "pvbatch or xvfb-run not found: no test of scripts/paraview_view.py "
                    "(scripts/install-deps.sh installs paraview, python3-paraview and xvfb)")
  endif()

  # The ensemble runner: local, under mpirun -np 2 and in shards, the same merged results
  # (tests/ensemble.sh; about 25 s, 110 s under the sanitizers).
  add_test(NAME ensemble_local_mpi_shards
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/ensemble.sh $<TARGET_FILE:facet>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch)

  # The command line: printed numbers checked against the study's table (d10: 2.73 cm3 at
  # 1.65 g/cm3 = 4.5045 g) and an error that names the file.
  add_test(NAME cli_info_rounded_d10_volume_and_mass
           COMMAND facet info ${CMAKE_SOURCE_DIR}/shapes/d10_rounded.obj --density 1650)
  set_tests_properties(cli_info_rounded_d10_volume_and_mass PROPERTIES
    PASS_REGULAR_EXPRESSION "rounding radius 0.001 m.*volume: 2.73e-06 m.3.*mass: 0.0045045 kg")
  add_test(NAME cli_info_names_a_missing_file
           COMMAND facet info no_such_die.stl)
  # Every scene in scenes/ must stay valid.
  file(GLOB FACET_SCENES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scenes/*.toml)
  foreach(scene ${FACET_SCENES})
    get_filename_component(name ${scene} NAME_WE)
    add_test(NAME cli_check_scene_${name} COMMAND facet check ${scene})
    set_tests_properties(cli_check_scene_${name} PROPERTIES PASS_REGULAR_EXPRESSION "is valid")
  endforeach()
  set_tests_properties(cli_info_names_a_missing_file PROPERTIES
    PASS_REGULAR_EXPRESSION "error: no_such_die.stl: no such file")
endif()
