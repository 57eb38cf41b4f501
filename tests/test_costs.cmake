# Read by ctest after the discovered tests. ctest -j starts the costliest tests first, so that
# no long case is left running alone at the end while other cores idle. Its own record of test
# times (Testing/Temporary/CTestCostData.txt) cannot hold names with spaces, so the validation
# cases carry their cost here: rough seconds on two cores, CI-sized (2026-12-16; the tank 2026-12-18, on both kernels).
set(mmsim_test_costs
  "^granular column" 135
  "^a rotating elastic cube" 130
  "^cantilever" 115
  "^a solid ball of phase" 105
  "^hydrostatic tank" 130
  "^liquids that mix" 35
  "^dam break" 45
  "^the elastic jelly lands" 60
  "^an elastic block dropped" 40
  "^a block sliding" 30
  "^an elastic block at rest" 20)
foreach(test IN LISTS mmsim_tests_validation)
  set(pairs ${mmsim_test_costs})
  while(pairs)
    list(POP_FRONT pairs pattern cost)
    if(test MATCHES "${pattern}")
      set_tests_properties("${test}" PROPERTIES COST ${cost})
    endif()
  endwhile()
endforeach()
