# Python tests of the training pipeline (weights/training), run with Debian's
# python3 (DEIXIS_PYTHON) and unittest; each module is one ctest entry.
set(_training_dir ${PROJECT_SOURCE_DIR}/weights/training)
foreach(_module takes generator pairing model train embedded naturalness_parts)
  add_test(NAME training_${_module}
           COMMAND ${DEIXIS_PYTHON} -m unittest -v tests.test_${_module}
           WORKING_DIRECTORY ${_training_dir})
  set_tests_properties(training_${_module} PROPERTIES
                       ENVIRONMENT "DEIXIS_SHARED_DIR=${DEIXIS_SHARED_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
