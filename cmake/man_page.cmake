# Makes mvfusion(1) with help2man from `mvfusion --help`, with a COMMANDS section that holds
# every command's own --help (cmake/install.cmake).
#   cmake -DMVFUSION=path/to/mvfusion -DHELP2MAN=path/to/help2man -DVERSION=0.1.0 -DOUTPUT=mvfusion.1 \
#         -P man_page.cmake
execute_process(COMMAND ${MVFUSION} help OUTPUT_VARIABLE help COMMAND_ERROR_IS_FATAL ANY)
string(REGEX REPLACE ".*\ncommands:\n" "" listing "${help}")
string(REGEX MATCHALL "\n  [a-z][a-z0-9-]*" names "\n${listing}")
set(section "[COMMANDS]\nEach command's options, as `mvfusion COMMAND --help` prints them.\n")
foreach(name IN LISTS names)
  string(STRIP "${name}" name)
  if(name STREQUAL "help")
    continue()
  endif()
  execute_process(COMMAND ${MVFUSION} ${name} --help OUTPUT_VARIABLE text COMMAND_ERROR_IS_FATAL ANY)
  # roff: a backslash is \e, a line may not start with a control character, a minus is \-.
  string(REPLACE "\\" "\\e" text "${text}")
  string(REPLACE "-" "\\-" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  string(APPEND section ".SS \"mvfusion ${name}\"\n.nf\n${text}.fi\n")
endforeach()
get_filename_component(folder ${OUTPUT} DIRECTORY)
file(WRITE ${folder}/commands.h2m "${section}")
execute_process(COMMAND ${HELP2MAN} --no-info --section=1 "--version-string=${VERSION}"
                        "--name=multi-level tabletop scene understanding from wrist-camera images"
                        --include=${folder}/commands.h2m --output=${OUTPUT} ${MVFUSION}
                COMMAND_ERROR_IS_FATAL ANY)
