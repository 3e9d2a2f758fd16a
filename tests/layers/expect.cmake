# The steps compile.cmake and planted.cmake share: running a command, and requiring that it
# was refused with a given message.

# run_step(<rc var> <output var> <command>...): the command's exit code, and its stdout and
# stderr together.
function(run_step rc_var out_var)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${rc_var} ${rc} PARENT_SCOPE)
  set(${out_var} "${out}${err}" PARENT_SCOPE)
endfunction()

# expect_refused(<what> <rc> <output> <expected>): fails the script unless the step `what`
# failed (rc not 0) with `expected` in its output.
function(expect_refused what rc out expect)
  if(rc EQUAL 0)
    message(FATAL_ERROR "${what}: accepted; expected it to fail with \"${expect}\"")
  endif()
  string(FIND "${out}" "${expect}" at)
  if(at LESS 0)
    message(FATAL_ERROR "${what}: failed, but without \"${expect}\":\n${out}")
  endif()
endfunction()
