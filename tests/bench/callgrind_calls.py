#!/usr/bin/env python3
"""Instructions per call of named functions in a callgrind profile (issue 22).

On the shared development machine CPU times move by 20-30 % with the load and there are no
hardware counters; callgrind's instruction counts are exact and load-independent, so small
bit-identical speed-ups are measured with them (docs/performance.md, third session):

  valgrind --tool=callgrind --callgrind-out-file=OUT build/tests/bench/world_bench \
      --benchmark_filter=BM_WarehouseStepFreeFlight --benchmark_min_time=3
  tests/bench/callgrind_calls.py OUT '^sortie::world::StepFreeFlight' 'Impl::Step\\(\\)'

(sortie itself does not run under valgrind: boost's erf_inv initialiser overflows in valgrind's
64-bit emulation of long double.)  Each PATTERN is a regular expression on the function's name;
every match prints its calls and its inclusive instructions per call.
"""
import collections
import re
import sys


def main(path, patterns):
    names = {}
    calls = collections.Counter()
    inclusive = collections.Counter()
    callee = None
    cost_follows = False
    with open(path) as profile:
        for line in profile:
            named = re.match(r'(c?fn)=\((\d+)\)(?: (.*))?', line)
            if named:
                kind, ident, name = named.groups()
                if name:
                    names[ident] = name.strip()
                if kind == 'cfn':
                    callee = ident
                continue
            if line.startswith('calls='):
                calls[callee] += int(line.split('=')[1].split()[0])
                cost_follows = True
                continue
            if cost_follows:
                fields = line.split()
                if len(fields) >= 2:
                    inclusive[callee] += int(fields[1])
                cost_follows = False
    for pattern in patterns:
        for ident, name in names.items():
            if re.search(pattern, name) and calls[ident]:
                print(f'{name[:90]:90s} calls {calls[ident]:9d}  Ir/call '
                      f'{inclusive[ident] / calls[ident]:9.0f}')


if __name__ == '__main__':
    if len(sys.argv) < 3:
        sys.exit('usage: callgrind_calls.py CALLGRIND_OUT PATTERN...')
    main(sys.argv[1], sys.argv[2:])
