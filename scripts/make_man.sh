#!/usr/bin/env bash
# Writes the man page sortie(1) to OUT, generated from the binary's own help (issue 17): the
# top-level help and every command's `--help` (the same option tables). Run by CMake at build
# time (target sortie_man) and installed to share/man/man1.
# Usage: make_man.sh SORTIE_BINARY OUT
set -euo pipefail
sortie=$1
exec > "$2.tmp"
trap 'rm -f "$2.tmp"' ERR
roff() { sed -e 's/\\/\\e/g' -e 's/^\./\\\&./' -e "s/^'/\\\\\&'/" -e 's/-/\\-/g'; }
version=$("$sortie" --version | awk '{print $2}')
echo ".TH SORTIE 1 \"\" \"sortie $version\" \"User Commands\""
echo ".SH NAME"
echo "sortie \\- write, check, test and fly fault\\-tolerant aerial\\-manipulation missions"
echo ".SH SYNOPSIS"
echo ".B sortie"
echo "[\\fB\\-\\-help\\fR] [\\fB\\-\\-version\\fR] \\fICOMMAND\\fR [\\fIARGS...\\fR]"
echo ".SH DESCRIPTION"
"$sortie" --help | sed -n '3p' | roff
echo ".SH COMMANDS"
commands=$("$sortie" --help | sed -n '/^commands:/,/^$/s/^  \([a-z]\+\) .*/\1/p')
for command in $commands; do
  summary=$("$sortie" --help | sed -n "s/^  $command \+\(.*\)/\1/p")
  echo ".SS sortie $command"
  echo "$summary" | roff
  help=$("$sortie" "$command" --help)
  echo ".PP"
  echo "$help" | sed -n '1s/^usage: //p' | roff | sed 's/^/.B /'
  # Options: "  -j, --jobs N    description" (continuation lines indented further).
  echo "$help" | sed -n '/^options:/,$p' | tail -n +2 | while IFS= read -r line; do
    if [[ $line =~ ^\ \ (-[a-zA-Z],\ |\ \ \ \ )(--[^ ]+( [^ ]+)?)(\ \ +(.*))?$ ]]; then
      echo ".TP"
      name="${BASH_REMATCH[1]}${BASH_REMATCH[2]}"
      echo "${name## }" | sed 's/^ *//' | roff | sed 's/^/.B /'
      [ -n "${BASH_REMATCH[5]}" ] && echo "${BASH_REMATCH[5]}" | roff
    elif [[ $line =~ ^\ +(.*)$ ]]; then
      echo "${BASH_REMATCH[1]}" | roff
    elif [ -n "$line" ]; then
      echo ".PP"
      echo "$line" | roff
    fi
  done
done
echo ".SH EXIT STATUS"
"$sortie" --help | sed -n '/^exit codes:/,$p' | sed 's/^exit codes: //' | roff
echo ".SH ENVIRONMENT"
echo ".TP"
echo ".B NO_COLOR"
echo "sortie writes no colour, on a terminal or not; NO_COLOR is therefore always honoured."
echo ".SH SEE ALSO"
echo "The README and docs/ of the source: language.md, engine.md, database.md, hardware.md."
mv "$2.tmp" "$2"
