cmake_minimum_required(VERSION 3.24)
project(mmsim VERSION 0.1.0 LANGUAGES C CXX)

# CUDA is optional: without nvcc the CPU build is complete. MMSIM_CUDA=AUTO takes it when found.
set(MMSIM_CUDA AUTO CACHE STRING "Build the CUDA backend: AUTO, ON or OFF")
set_property(CACHE MMSIM_CUDA PROPERTY STRINGS AUTO ON OFF)
if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
  set(CMAKE_CUDA_ARCHITECTURES 90)  # H100 / H200; -DCMAKE_CUDA_ARCHITECTURES=... to change
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

set(MMSIM_HAVE_CUDA OFF)
if(NOT MMSIM_CUDA STREQUAL "OFF")
  include(CheckLanguage)
  if(NOT CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    enable_language(CUDA)
    find_package(CUDAToolkit REQUIRED)
    set(MMSIM_HAVE_CUDA ON)
  elseif(MMSIM_CUDA STREQUAL "ON")
    message(FATAL_ERROR "MMSIM_CUDA=ON but no CUDA compiler was found")
  endif()
endif()
message(STATUS "mmsim CUDA backend: ${MMSIM_HAVE_CUDA}")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CUDA_STANDARD 17)
set(CMAKE_CUDA_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB
     /usr/local/lib/cmake/OpenVDB)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenVDB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(TBB REQUIRED)
find_package(Catch2 2 REQUIRED)

# Sources that launch kernels through solver/launch.h: nvcc compiles them when CUDA is on so
# that each launch is instantiated as a CUDA kernel; g++ compiles them otherwise.
# Every module in modules/ launches kernels: a new module is new files there, found by the glob.
file(GLOB MODULE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/modules/*_module.cpp)
set(DEVICE_SOURCES
  solver/particle_store.cpp
  solver/neighbour_grid.cpp
  solver/simulation.cpp
  solver/field_sampler.cpp
  ${MODULE_SOURCES}
)
set(HOST_SOURCES
  solver/backend_cpu.cpp
  solver/pass_timing.cpp
  solver/parameters.cpp
  solver/material_constants.cpp
  solver/energy.cpp
  modules/registry.cpp
  io/json_reader.cpp
  io/scene.cpp
  io/scene_keys.cpp
  io/scene_setup.cpp
  io/particle_frame_hdf5.cpp
  driver/run_scene.cpp
  driver/bench.cpp
  driver/cost_estimate.cpp
  io/vdb_cache.cpp
  io/mesh_source.cpp
  io/frame_writer.cpp
  io/xdmf.cpp
  io/atomic_file.cpp
  io/hdf5_support.cpp
  io/checkpoint.cpp
  driver/run_summary.cpp
  driver/progress.cpp
  driver/output_folder.cpp
  io/cache_info.cpp
)
if(MMSIM_HAVE_CUDA)
  set_source_files_properties(${DEVICE_SOURCES} PROPERTIES LANGUAGE CUDA)
  list(APPEND HOST_SOURCES solver/backend_cuda.cu)
else()
  list(APPEND HOST_SOURCES solver/backend_nocuda.cpp)
endif()

add_library(mmsim_core STATIC ${DEVICE_SOURCES} ${HOST_SOURCES})
target_include_directories(mmsim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mmsim_core PUBLIC nlohmann_json::nlohmann_json spdlog::spdlog TBB::tbb Eigen3::Eigen
                      OpenVDB::openvdb ${HDF5_C_LIBRARIES})
target_include_directories(mmsim_core PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_options(mmsim_core PRIVATE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra>
  $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda --expt-relaxed-constexpr -Xcompiler=-Wall>)
target_compile_definitions(mmsim_core PUBLIC MMSIM_VERSION="${PROJECT_VERSION}")
if(MMSIM_HAVE_CUDA)
  target_compile_definitions(mmsim_core PUBLIC MMSIM_HAVE_CUDA=1)
  # Static CUDA runtime: a node needs only the GPU driver.
  set_target_properties(mmsim_core PROPERTIES CUDA_RUNTIME_LIBRARY Static CUDA_SEPARABLE_COMPILATION OFF)
  target_link_libraries(mmsim_core PUBLIC CUDA::cudart_static)
endif()

add_executable(mmsim apps/mmsim.cpp)
target_link_libraries(mmsim PRIVATE mmsim_core CLI11::CLI11)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
