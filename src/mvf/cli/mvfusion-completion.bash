# bash completion of mvfusion, installed as share/bash-completion/completions/mvfusion
# (cmake/install.cmake). It reads the commands from `mvfusion help` and each command's options from
# its --help, once per shell, so that it never disagrees with the program it completes: commands,
# option names, the choices of an option that has them (`--detector TEXT:{textured,dope,files}`),
# and file names elsewhere.

declare -gA _mvfusion_help_cache

# The output of `PROGRAM ARGS...`, run once per shell.
_mvfusion_output() {
  local key="$*"
  if [[ -z ${_mvfusion_help_cache[$key]+set} ]]; then
    _mvfusion_help_cache[$key]=$("$@" 2>/dev/null)
  fi
  printf '%s\n' "${_mvfusion_help_cache[$key]}"
}

_mvfusion() {
  local program=${COMP_WORDS[0]} cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD - 1]}
  COMPREPLY=()
  if ((COMP_CWORD == 1)); then
    local commands
    commands=$(_mvfusion_output "$program" help | sed -n '/^commands:/,$ s/^  \([a-z][a-z0-9-]*\) .*/\1/p')
    mapfile -t COMPREPLY < <(compgen -W "$commands --help --version" -- "$cur")
    return
  fi
  local help
  help=$(_mvfusion_output "$program" "${COMP_WORDS[1]}" --help)
  # CLI11's option lines: "  -o,--out TEXT REQUIRED  ...", "  --debug  ...", a value's type in capitals.
  if [[ $cur == -* ]]; then
    local options
    options=$(awk '/^  -/ { n = split($1, names, ","); for (i = 1; i <= n; i++) print names[i] }' <<<"$help")
    mapfile -t COMPREPLY < <(compgen -W "$options" -- "$cur")
    return
  fi
  if [[ $prev == -* ]]; then
    local value
    value=$(awk -v option="$prev" '/^  -/ { n = split($1, names, ",");
      for (i = 1; i <= n; i++) if (names[i] == option) { print ($2 ~ /^[A-Z]/) ? $2 : "FLAG"; exit } }' <<<"$help")
    case $value in
      *'{'*'}'*)
        local choices=${value#*\{}
        choices=${choices%%\}*}
        mapfile -t COMPREPLY < <(compgen -W "${choices//,/ }" -- "$cur")
        return
        ;;
      INT* | UINT* | FLOAT* | NUMBER*) return ;;
    esac
  fi
  compopt -o filenames 2>/dev/null
  mapfile -t COMPREPLY < <(compgen -f -- "$cur")
}

complete -F _mvfusion mvfusion
