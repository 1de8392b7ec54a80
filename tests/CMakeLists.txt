# Tests that cross modules: the real CLI binary, and the physics checks of
# MODELS.md at CI scale. Unit tests live beside the code they test.
add_subdirectory(testing)
add_subdirectory(physics)
add_subdirectory(integration)
# The web dashboard in headless Chromium (skipped where it is not installed).
if(TARGET tapsim-server AND TARGET tapsim-worker)
  add_subdirectory(browser)
endif()
