# cmake -DINPUT=file -DOUTPUT=file.cpp -DURL=/static/x -DSYMBOL=kFile3 -P embed_file.cmake
# Writes a C++ source that defines shadelab::server::static_data::SYMBOL, an EmbeddedFile with
# the bytes of INPUT, the URL path it is served at, and a strong ETag (the SHA-256 of the bytes,
# 128 bits of it, so a change of content always changes the tag; the hash is also what makes the
# preprocessed source differ, so compiler caches never serve stale bytes).
file(READ "${INPUT}" hex HEX)
file(SHA256 "${INPUT}" sha)
string(SUBSTRING "${sha}" 0 32 tag)
string(LENGTH "${hex}" hex_len)
math(EXPR size "${hex_len} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
# Lines of 32 bytes keep the generated file readable by tools that read lines.
string(REGEX REPLACE "((0x..,){32})" "\\1\n" bytes "${bytes}")
file(WRITE "${OUTPUT}"
  "// Generated from ${INPUT}; do not edit.\n"
  "#include \"server/static_files.h\"\n\n"
  "namespace shadelab::server::static_data {\nnamespace {\n"
  "constexpr unsigned char kBytes[${size} + 1] = {\n${bytes} 0};\n}  // namespace\n"
  "extern const EmbeddedFile ${SYMBOL};\n"
  "constinit const EmbeddedFile ${SYMBOL} = {\"${URL}\", kBytes, ${size}, \"\\\"${tag}\\\"\"};\n"
  "}  // namespace shadelab::server::static_data\n")
