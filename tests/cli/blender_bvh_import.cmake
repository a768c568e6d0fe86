# Writes a BVH and CSV with `deixis retarget` and has Blender import the BVH
# (tests/cli/blender_bvh_import.py). Skipped (77) when Blender is not installed:
# it is not among the build's dependencies.
find_program(BLENDER blender)
if(NOT BLENDER)
  message("blender not found: skipped (apt-get install blender to run this test)")
  cmake_language(EXIT 77)
endif()
foreach(axes model right-handed)
  set(bvh ${WORK}/blender-${axes}.bvh)
  set(csv ${WORK}/blender-${axes}.csv)
  execute_process(COMMAND ${CLI} retarget --bvh ${bvh} --bvh-axes ${axes} --out ${csv} ${SESSION} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "deixis retarget failed (${rc})")
  endif()
  execute_process(COMMAND ${BLENDER} -b --factory-startup --python ${SCRIPT} -- ${bvh} ${csv} ${axes} 17
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX MATCH "blender_bvh_import: [^\n]*" line "${out}")
  message("${axes}: ${line}")
  if(NOT rc EQUAL 0 OR NOT line MATCHES "worst joint deviation")
    message(FATAL_ERROR "Blender import (${axes}) failed (${rc}):\n${out}\n${err}")
  endif()
endforeach()
