# Tests that cross modules: the real CLI binary, and the physics checks of
# MODELS.md at CI scale. Unit tests live beside the code they test.
add_subdirectory(testing)
add_subdirectory(physics)
add_subdirectory(integration)
add_subdirectory(fuzz)
# The web dashboard in headless Chromium (skipped where it is not installed).
add_subdirectory(browser)
# Slurm, install rules and systemd units (label deploy).
add_subdirectory(deploy)

# The layering of docs/architecture.md: scripts/check-layering on this tree,
# and on small trees with a wrong arrow (which it must refuse).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME layering.check
  COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check-layering ${PROJECT_SOURCE_DIR})
add_test(NAME layering.check_layering_test
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering_test.py
    ${PROJECT_SOURCE_DIR}/scripts/check-layering)
set_tests_properties(layering.check layering.check_layering_test PROPERTIES LABELS unit)
