# cmake -DINPUT=file -DOUTPUT=file.cc -DSYMBOL=name -P embed_text.cmake
# Writes a C++ source defining `extern const char mvf::SYMBOL[]` holding INPUT's text, so that the
# binary carries it (the viewer's bundled script) and needs no file at run time. `</script` is
# escaped as `<\/script`, which means the same in JavaScript, so the text can sit in an HTML
# <script> element.
file(READ "${INPUT}" text)
string(REPLACE "</script" "<\\/script" text "${text}")
string(FIND "${text}" ")mvf_embedded\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter")
endif()
file(WRITE "${OUTPUT}.tmp" "namespace mvf {\nextern const char ${SYMBOL}[];\nconst char ${SYMBOL}[] = R\"mvf_embedded(${text})mvf_embedded\";\n}  // namespace mvf\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
