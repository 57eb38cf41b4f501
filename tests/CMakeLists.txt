add_executable(mmsim_tests
  main.cpp
  sph_kernel_test.cpp
  neighbour_grid_test.cpp
  scene_test.cpp
  particle_frame_test.cpp
  hydrostatic_test.cpp
  dam_break_test.cpp
  gpu_parity_test.cpp
  simulation_test.cpp
  elastoplastic_test.cpp
  solid_operators_test.cpp
  cantilever_test.cpp
  rotating_cube_test.cpp
  solid_wall_contact_test.cpp
  hourglass_control_test.cpp
  walls_test.cpp
  column_collapse_test.cpp
  vdb_cache_test.cpp
  frame_writer_test.cpp
  mesh_source_test.cpp
  heat_conduction_test.cpp
  phase_change_test.cpp
  cahn_hilliard_test.cpp
  mixture_test.cpp
  scene_keys_test.cpp
  cost_estimate_test.cpp
  energy_test.cpp
  pass_timing_test.cpp
  backend_test.cpp
  neighbour_probe.cpp
)
target_link_libraries(mmsim_tests PRIVATE mmsim_core Catch2::Catch2)
target_compile_definitions(mmsim_tests PRIVATE MMSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# neighbour_probe.cpp launches a pair loop on either backend, so nvcc compiles it when CUDA is on.
if(MMSIM_HAVE_CUDA)
  set_source_files_properties(neighbour_probe.cpp PROPERTIES LANGUAGE CUDA)
  target_compile_options(mmsim_tests PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda>)
endif()

# One ctest entry per Catch2 test case, so that `ctest -j` spreads them over the cores. The
# label is the test's first tag of gpu, validation, io, unit (each case gets one label and one
# entry); [gpu] tests need a CUDA device, so machines without one run `ctest -LE gpu`
# (scripts/test.sh chooses). Listing the cases runs the test binary after each build.
include(Catch)
set(excluded "")
foreach(group gpu validation io unit)
  catch_discover_tests(mmsim_tests TEST_SPEC "[${group}]${excluded}" TEST_LIST mmsim_tests_${group}
                       PROPERTIES LABELS ${group})
  string(APPEND excluded "~[${group}]")
endforeach()
# The cli test costs about 70 s; the long validation cases get theirs in test_costs.cmake.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/test_costs.cmake)

add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:mmsim> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli PROPERTIES LABELS io COST 70)

# A single-node Slurm of its own (tests/slurm_test.sh); skipped (77) where Slurm cannot start.
add_test(NAME slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:mmsim> ${CMAKE_SOURCE_DIR})
set_tests_properties(slurm PROPERTIES LABELS io COST 170 SKIP_RETURN_CODE 77)
# The same on a GPU node: the GPUs as gres, tasks on --gres=gpu:1 and the cuda backend.
add_test(NAME slurm_gpu COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:mmsim> ${CMAKE_SOURCE_DIR} --gpu)
set_tests_properties(slurm_gpu PROPERTIES LABELS gpu SKIP_RETURN_CODE 77)
# Blender previews of two small caches (tests/preview_test.sh); skipped (77) without Blender.
add_test(NAME preview COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/preview_test.sh $<TARGET_FILE:mmsim> ${CMAKE_SOURCE_DIR})
set_tests_properties(preview PROPERTIES LABELS io COST 60 SKIP_RETURN_CODE 77)
