# Deployment tests (label deploy): the real binaries under a real Slurm
# (slurm_test.py: munged, slurmctld and slurmd started by the test, as root),
# and the install tree with its systemd units. They FAIL where Slurm or
# root is missing (CI installs them: scripts/install-deps); set
# TAPSIM_SKIP_SLURM_TEST=1 to skip the Slurm one (exit 77) elsewhere.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME deploy.slurm
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.py
    --server-bin $<TARGET_FILE:tapsim-server>
    --worker-bin $<TARGET_FILE:tapsim-worker>
    --cli-bin $<TARGET_FILE:tapsim>
    --autoscale-bin $<TARGET_FILE:tapsim-autoscale>
    --job-script ${PROJECT_SOURCE_DIR}/deploy/slurm/tapsim-worker.sbatch)
set_tests_properties(deploy.slurm PROPERTIES LABELS deploy TIMEOUT 400 SKIP_RETURN_CODE 77)

# A backup taken while a sweep runs: integrity_check, the finished run byte
# for byte, and a server restored on it finishing the rest.
add_test(NAME deploy.backup
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/backup_test.py
    --server-bin $<TARGET_FILE:tapsim-server>
    --cli-bin $<TARGET_FILE:tapsim>)
set_tests_properties(deploy.backup PROPERTIES LABELS deploy TIMEOUT 400)

# cmake --install to a temporary prefix; systemd-analyze verify and
# security --offline on the installed units.
add_test(NAME deploy.install
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/install_test.py
    --build-dir ${PROJECT_BINARY_DIR})
set_tests_properties(deploy.install PROPERTIES LABELS deploy TIMEOUT 300)

# Durations on the command lines: bad ones exit 2; --give-up-after exits 3.
add_test(NAME deploy.duration_flags
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/flags_test.py
    --server-bin $<TARGET_FILE:tapsim-server>
    --worker-bin $<TARGET_FILE:tapsim-worker>
    --autoscale-bin $<TARGET_FILE:tapsim-autoscale>)
set_tests_properties(deploy.duration_flags PROPERTIES LABELS deploy TIMEOUT 120)
