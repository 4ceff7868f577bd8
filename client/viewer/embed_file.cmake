# Turns a text file into a C++ source defining `const char NAME[]` in
# namespace NAMESPACE, so that a program carries the file (the viewer's page
# template) without reading it at run time.
#   cmake -DINPUT=... -DOUTPUT=... -DNAME=... -DNAMESPACE=... -P embed_file.cmake
# The file is split into raw-string pieces of at most 16000 bytes: compilers
# may cap one string literal's length (C++ guarantees only 65 536 bytes).
file(READ "${INPUT}" content)
string(LENGTH "${content}" length)
set(delimiter "rbplan_embed")
string(FIND "${content}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )${delimiter}\"")
endif()
set(pieces "")
set(offset 0)
while(offset LESS length)
  string(SUBSTRING "${content}" ${offset} 16000 piece)
  string(APPEND pieces "R\"${delimiter}(${piece})${delimiter}\"\n")
  math(EXPR offset "${offset} + 16000")
endwhile()
file(WRITE "${OUTPUT}.tmp"
     "// Generated from ${INPUT} by embed_file.cmake; do not edit.\n"
     "namespace ${NAMESPACE} {\nextern const char ${NAME}[];\nconst char ${NAME}[] =\n${pieces};\n}\n")
# Only a changed file is replaced, so that a rebuild recompiles nothing else.
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
