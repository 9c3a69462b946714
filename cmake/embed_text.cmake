# Embed a text file as a C++ string_view constant: cmake -DINPUT=... -DOUTPUT=... -DNAME=... -P embed_text.cmake
# [-DPREPEND=a,b,...]: those files' text first, in order (one script of several sources).
file(READ "${INPUT}" content)
set(names "")
if(DEFINED PREPEND)
  string(REPLACE "," ";" prepends "${PREPEND}")
  set(first "")
  foreach(f IN LISTS prepends)
    file(READ "${f}" text)
    set(first "${first}${text}\n")
    get_filename_component(n "${f}" NAME)
    set(names "${names}${n}, ")
  endforeach()
  set(content "${first}${content}")
endif()
string(FIND "${content}" ")rotoropt_embed\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )rotoropt_embed\"")
endif()
get_filename_component(source_name "${INPUT}" NAME)
set(source_name "${names}${source_name}")
file(WRITE "${OUTPUT}.tmp" "// Generated at build time from ${source_name} by cmake/embed_text.cmake; do not edit.
#pragma once
#include <string_view>
namespace rotoropt::report {
inline constexpr std::string_view ${NAME} = R\"rotoropt_embed(${content})rotoropt_embed\";
}  // namespace rotoropt::report
")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
