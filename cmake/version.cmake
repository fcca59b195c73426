# Writes generated/version.hpp with the current `git describe` at every build (run by the
# hopper_version target), so results name the commit they were built from, not the one
# cmake was configured at. configure_file rewrites the header only when it changes.
execute_process(COMMAND git describe --always --dirty --tags WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE HOPPER_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HOPPER_GIT)
  set(HOPPER_GIT "unknown")
endif()
set(CMAKE_SOURCE_DIR ${SRC})
configure_file(${SRC}/core/version.hpp.in ${OUT} @ONLY)
