# Embed a text file as a C++ string_view constant: cmake -DINPUT=... -DOUTPUT=... -DNAME=... -P embed_text.cmake
# [-DPREPEND=file]: that file's text first (one script of two sources).
file(READ "${INPUT}" content)
if(DEFINED PREPEND)
  file(READ "${PREPEND}" first)
  set(content "${first}\n${content}")
  get_filename_component(first_name "${PREPEND}" NAME)
endif()
string(FIND "${content}" ")rotoropt_embed\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )rotoropt_embed\"")
endif()
get_filename_component(source_name "${INPUT}" NAME)
if(DEFINED PREPEND)
  set(source_name "${first_name} and ${source_name}")
endif()
file(WRITE "${OUTPUT}.tmp" "// Generated at build time from ${source_name} by cmake/embed_text.cmake; do not edit.
#pragma once
#include <string_view>
namespace rotoropt::report {
inline constexpr std::string_view ${NAME} = R\"rotoropt_embed(${content})rotoropt_embed\";
}  // namespace rotoropt::report
")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
