# cmake -DINPUT=file -DOUTPUT=file.cpp -DHEADER=server/x.h -DFUNCTION=name -P embed_text.cmake
# Writes a C++ source whose FUNCTION() returns the bytes of INPUT as a std::string_view.
file(READ "${INPUT}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
file(WRITE "${OUTPUT}" "// Generated from ${INPUT}; do not edit.\n#include \"${HEADER}\"\n\n"
  "namespace shadelab::server {\nnamespace {\nconstexpr char kText[] = {${bytes} 0};\n}\n"
  "std::string_view ${FUNCTION}() { return {kText, sizeof kText - 1}; }\n"
  "}  // namespace shadelab::server\n")
