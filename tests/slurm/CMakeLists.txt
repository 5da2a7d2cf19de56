# Issue 14: the Slurm executor against a real single-node Slurm that the test starts itself
# (local_slurm.sh: slurm-wlm and munge, installed where missing). Exit 77, reported by ctest as a
# skip with the harness's reason, only where Slurm cannot start on this machine.
add_test(NAME service.slurm_executor
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/slurm_executor_test.py $<TARGET_FILE:pdsfem>
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:fake_engine>)
set_tests_properties(service.slurm_executor PROPERTIES TIMEOUT 1800 SKIP_RETURN_CODE 77)
