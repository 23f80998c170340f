# Writes OUT = a header defining `inline constexpr const char NAME[]`, the text of IN as a raw
# string literal, so that a file kept in its own format (the replay page's HTML) is compiled
# in. Refuses a text that would end the literal early.
file(READ "${IN}" text)
set(delimiter "uavarena_embed")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains ')${delimiter}\"', which ends the raw string literal")
endif()
file(WRITE "${OUT}.tmp"
     "// Generated from ${IN} by cmake/embed_text.cmake; edit that file instead.\n"
     "#pragma once\n"
     "inline constexpr const char ${NAME}[] = R\"${delimiter}(${text})${delimiter}\";\n")
file(RENAME "${OUT}.tmp" "${OUT}")
