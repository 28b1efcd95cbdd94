# Writes a C++ source defining `const unsigned char SYMBOL[]` and `SYMBOL##Size` with the
# bytes of INPUT, in namespace hemiface. usage: cmake -DINPUT=f -DOUTPUT=f.cc -DSYMBOL=name -P embed_file.cmake
file(READ "${INPUT}" hex HEX)
string(LENGTH "${hex}" hex_length)
math(EXPR size "${hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" bytes "${bytes}")
file(WRITE "${OUTPUT}" "// Generated from ${INPUT} by cmake/embed_file.cmake; do not edit.\nnamespace hemiface {\nextern const unsigned char ${SYMBOL}[];\nextern const unsigned long ${SYMBOL}Size;\nconst unsigned char ${SYMBOL}[] = {\n${bytes}0x00};\nconst unsigned long ${SYMBOL}Size = ${size};\n}  // namespace hemiface\n")
