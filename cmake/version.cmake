# Writes OUTPUT, the header of `rotoropt --version` (cmake/version.hpp.in), from VERSION and the commit
# of the source tree SOURCE_DIR. Run by the build (target rotoropt_version) at every build, so that the
# commit is that of the sources built without re-running cmake; configure_file rewrites the header only
# when its text changes, so an unchanged commit recompiles nothing.
#   COMMIT  given (-DROTOROPT_COMMIT=... at configure time, e.g. for a tarball): used as it is
#   GIT     the git program; without it, or outside a git checkout of SOURCE_DIR, the commit is "unknown"
set(ROTOROPT_VERSION "${VERSION}")
set(ROTOROPT_COMMIT_TEXT "${COMMIT}")
if(ROTOROPT_COMMIT_TEXT STREQUAL "" AND GIT)
  # Only SOURCE_DIR's own repository: sources unpacked inside some other checkout are not its commit.
  execute_process(COMMAND "${GIT}" rev-parse --show-toplevel WORKING_DIRECTORY "${SOURCE_DIR}"
                  OUTPUT_VARIABLE top RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rc EQUAL 0)
    file(REAL_PATH "${top}" top)
    file(REAL_PATH "${SOURCE_DIR}" source)
  endif()
  if(rc EQUAL 0 AND top STREQUAL source)
    execute_process(COMMAND "${GIT}" describe --always --dirty --abbrev=12 WORKING_DIRECTORY "${SOURCE_DIR}"
                    OUTPUT_VARIABLE described RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(rc EQUAL 0)
      set(ROTOROPT_COMMIT_TEXT "${described}")
    endif()
  endif()
endif()
if(ROTOROPT_COMMIT_TEXT STREQUAL "")
  set(ROTOROPT_COMMIT_TEXT "unknown")
endif()
# Characters that would end the C++ string.
string(REGEX REPLACE "[^A-Za-z0-9._+-]" "_" ROTOROPT_COMMIT_TEXT "${ROTOROPT_COMMIT_TEXT}")
configure_file("${CMAKE_CURRENT_LIST_DIR}/version.hpp.in" "${OUTPUT}" @ONLY)
