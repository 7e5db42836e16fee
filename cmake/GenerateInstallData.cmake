# Build-time generator of the installed data that comes from the built programs (cmake -P):
#
#   -DWHAT=presets -DFIVEBAR=<fivebar> -DOUTPUT_DIR=<dir> -DSTAMP=<file>
#       one <name>.json per preset of `fivebar params --list-presets`, as `fivebar params
#       --preset <name>` prints it (files of presets no longer listed are removed);
#   -DWHAT=man -DPROGRAM=<name> -DPROGRAM_DIRS=<dir;dir> -DHELP2MAN=<help2man> -DGZIP=<gzip>
#       -DDESCRIPTION=<text> -DSOURCE=<text> -DOUTPUT=<name.1.gz> -DSEE_ALSO=<name;name>
#       [-DSUBCOMMANDS=ON] [-DVERSION_STRING=<name version>]
#       the man page of <name> from its --help and --version (help2man), gzipped (Debian policy).
#       The program is found through PATH, so that its usage line reads "<name>", not the build
#       tree's path. With SUBCOMMANDS, a COMMANDS section holds every subcommand's --help; SEE ALSO
#       names the other programs of SEE_ALSO; VERSION_STRING replaces what --version prints.
# The programs run with QT_QPA_PLATFORM=offscreen (the studio's --help needs no display).

cmake_minimum_required(VERSION 3.25)
set(ENV{QT_QPA_PLATFORM} offscreen)
set(ENV{LC_ALL} C.UTF-8)

function(_run out)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    string(REPLACE ";" " " _cmd "${ARGN}")
    message(FATAL_ERROR "GenerateInstallData: `${_cmd}` failed (${_rc}): ${_err}")
  endif()
  set(${out} "${_out}" PARENT_SCOPE)
endfunction()

# Roff-safe text for a no-fill block: backslashes doubled as \e, a leading . or ' neutralized.
function(_roff out text)
  string(REPLACE "\\" "\\e" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

if(WHAT STREQUAL "presets")
  _run(_list "${FIVEBAR}" params --list-presets)
  string(REGEX MATCHALL "(^|\n)[a-z0-9_-]+\t" _heads "${_list}")
  if(NOT _heads)
    message(FATAL_ERROR "GenerateInstallData: `fivebar params --list-presets` listed no preset")
  endif()
  file(MAKE_DIRECTORY "${OUTPUT_DIR}")
  set(_names "")
  foreach(_h IN LISTS _heads)
    string(STRIP "${_h}" _name)
    list(APPEND _names "${_name}")
    _run(_json "${FIVEBAR}" params --preset "${_name}")
    file(WRITE "${OUTPUT_DIR}/${_name}.json.tmp" "${_json}")
    file(RENAME "${OUTPUT_DIR}/${_name}.json.tmp" "${OUTPUT_DIR}/${_name}.json")
  endforeach()
  file(GLOB _old "${OUTPUT_DIR}/*.json")
  foreach(_f IN LISTS _old)
    get_filename_component(_n "${_f}" NAME_WE)
    if(NOT _n IN_LIST _names)
      file(REMOVE "${_f}")
    endif()
  endforeach()
  file(WRITE "${STAMP}" "${_names}\n")
elseif(WHAT STREQUAL "man")
  string(REPLACE ";" ":" _path "${PROGRAM_DIRS}")
  set(ENV{PATH} "${_path}:$ENV{PATH}")
  get_filename_component(_dir "${OUTPUT}" DIRECTORY)
  get_filename_component(_base "${OUTPUT}" NAME)
  string(REGEX REPLACE "\\.gz$" "" _page "${_dir}/${_base}")
  set(_include "${_page}.include")
  set(_text "")
  if(SUBCOMMANDS)
    # The subcommands are the lines under "Subcommands:" of the program's --help.
    _run(_help "${PROGRAM}" --help)
    string(FIND "${_help}" "Subcommands:\n" _at)
    if(_at EQUAL -1)
      message(FATAL_ERROR "GenerateInstallData: ${PROGRAM} --help lists no subcommands")
    endif()
    string(SUBSTRING "${_help}" ${_at} -1 _subs)
    string(REGEX MATCHALL "\n  [a-z][a-z0-9-]*" _names "${_subs}")
    string(APPEND _text "[COMMANDS]\nEach command has its own \\fB--help\\fR, reproduced here.\n")
    foreach(_n IN LISTS _names)
      string(STRIP "${_n}" _n)
      _run(_sub "${PROGRAM}" ${_n} --help)
      _roff(_sub "${_sub}")
      string(APPEND _text ".SS ${_n}\n.nf\n${_sub}.fi\n")
    endforeach()
  endif()
  # SEE ALSO: the other programs' pages and the documentation.
  set(_see "")
  foreach(_other IN LISTS SEE_ALSO)
    if(NOT _other STREQUAL PROGRAM)
      string(APPEND _see "${_sep}.BR ${_other} (1)")
      set(_sep ",\n")
    endif()
  endforeach()
  string(APPEND _text "[SEE ALSO]\n${_see}\n.PP\nThe documentation: share/doc/fivebar-studio under the "
         "installation prefix (README.md, docs/), and \\fB${PROGRAM} --help\\fR.\n")
  file(WRITE "${_include}" "${_text}")
  set(_version "")
  if(DEFINED VERSION_STRING AND NOT VERSION_STRING STREQUAL "")
    set(_version "--version-string=${VERSION_STRING}")
  endif()
  _run(_ignored "${HELP2MAN}" --no-info --section=1 "--name=${DESCRIPTION}" "--source=${SOURCE}"
       "--include=${_include}" "--output=${_page}" ${_version} "${PROGRAM}")
  file(REMOVE "${OUTPUT}")
  _run(_ignored "${GZIP}" -9 -n -f "${_page}")
else()
  message(FATAL_ERROR "GenerateInstallData: WHAT must be presets or man, not \"${WHAT}\"")
endif()
