# `gaitopt solve JOB -o OUT` on a bad job: exit code 2, EXPECTED in stderr, no result file.
# Run as: cmake -DGAITOPT=... -DJOB=... -DEXPECTED=... -P test_bad_job.cmake
set(out "${CMAKE_CURRENT_BINARY_DIR}/bad_job_result_${EXPECTED}.json")
string(MAKE_C_IDENTIFIER "${out}" id)
set(out "${CMAKE_CURRENT_BINARY_DIR}/${id}.json")
file(REMOVE "${out}")
execute_process(COMMAND "${GAITOPT}" solve "${JOB}" -o "${out}" --quiet
                RESULT_VARIABLE code OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr
                TIMEOUT 60)
if(NOT code EQUAL 2)
  message(FATAL_ERROR "exit code ${code}, expected 2\nstdout: ${stdout}\nstderr: ${stderr}")
endif()
string(FIND "${stderr}" "${EXPECTED}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "stderr does not name '${EXPECTED}':\n${stderr}")
endif()
if(EXISTS "${out}")
  message(FATAL_ERROR "a result was written for a bad job")
endif()
message(STATUS "exit 2, stderr: ${stderr}")
