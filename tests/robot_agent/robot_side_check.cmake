# cmake -DNM=nm -DROBOT_SIDE=a;b -DSIM_SIDE=c -P robot_side_check.cmake
# Fails if a robot-side binary or library defines or references a simulator or renderer
# symbol, or if the sim-side library does not (the check would then prove nothing).
set(forbidden "cdemo::sim::" "cdemo::vision::Renderer" "cdemo::sim_backend::")

function(symbols file out_var)
  execute_process(COMMAND ${NM} -C ${file} OUTPUT_VARIABLE text ERROR_VARIABLE err
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} -C ${file} failed (${rc}): ${err}")
  endif()
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

foreach(file IN LISTS ROBOT_SIDE)
  symbols(${file} text)
  foreach(pattern IN LISTS forbidden)
    string(FIND "${text}" "${pattern}" at)
    if(NOT at EQUAL -1)
      string(SUBSTRING "${text}" ${at} 160 context)
      message(FATAL_ERROR "robot-side ${file} has a symbol of '${pattern}': ${context}")
    endif()
  endforeach()
  message(STATUS "${file}: no simulator or renderer symbol")
endforeach()

foreach(file IN LISTS SIM_SIDE)
  symbols(${file} text)
  string(FIND "${text}" "cdemo::sim::Simulator" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "control: ${file} should reference cdemo::sim::Simulator but does not")
  endif()
  message(STATUS "control: ${file} references cdemo::sim::Simulator")
endforeach()
