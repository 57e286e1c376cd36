# bash completion for sortie (issue 17). Installed as share/bash-completion/completions/sortie.
# The commands and options come from the binary itself (`sortie --help`, `sortie CMD --help`,
# the same option tables that print the help), so this file never goes out of date.
_sortie() {
  local cur prev words cword
  _init_completion 2> /dev/null || {
    cur=${COMP_WORDS[COMP_CWORD]}
    prev=${COMP_WORDS[COMP_CWORD - 1]}
    words=("${COMP_WORDS[@]}")
    cword=$COMP_CWORD
  }
  local sortie=${words[0]}
  if [ "$cword" -eq 1 ]; then
    local commands
    commands=$("$sortie" --help 2> /dev/null | sed -n '/^commands:/,/^$/s/^  \([a-z]\+\) .*/\1/p')
    mapfile -t COMPREPLY < <(compgen -W "$commands --help --version" -- "$cur")
    return
  fi
  local command=${words[1]}
  case $prev in
    --engine) mapfile -t COMPREPLY < <(compgen -W "interp msm" -- "$cur"); return ;;
    --controller) mapfile -t COMPREPLY < <(compgen -W "acceleration mpc" -- "$cur"); return ;;
    --format)
      mapfile -t COMPREPLY < <(compgen -W "table text json csv csv-metrics" -- "$cur")
      return
      ;;
    --plots) mapfile -t COMPREPLY < <(compgen -d -- "$cur"); return ;;
  esac
  if [[ $cur == -* ]]; then
    local options
    options=$("$sortie" "$command" --help 2> /dev/null |
      grep -E '^  (-[a-zA-Z], |    )--' | grep -oE -- '--[a-z][a-z0-9-]*' | sort -u)
    mapfile -t COMPREPLY < <(compgen -W "$options" -- "$cur")
    return
  fi
  mapfile -t COMPREPLY < <(compgen -f -- "$cur")
}
complete -o filenames -F _sortie sortie
