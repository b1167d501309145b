# bench/clean/: mocap-clean --ndjson against bench/reference_clean.py on the paper-scale corpus.
if python3.found() and 'mocap-clean' in client_exes and 'mocap-synth' in client_exes
  benchmark('clean', python3,
    args : [files('run_clean.py'), '--synth', client_exes['mocap-synth'],
            '--clean', client_exes['mocap-clean'], '--reference', files('../reference_clean.py')] +
           (client_exes.has_key('mocap-convert') ? ['--convert', client_exes['mocap-convert']] : []),
    timeout : 600)
endif
# mocap-clean of this build against a previous build (MOCAP_BASE_CLEAN), side by side.
if python3.found() and 'mocap-clean' in client_exes and 'mocap-synth' in client_exes
  benchmark('clean-pair', python3,
    args : [files('run_pair.py'), '--synth', client_exes['mocap-synth'],
            '--clean', client_exes['mocap-clean']],
    timeout : 600)
endif

# The settled tier's two methods side by side (issue 15): --method iir against --method fft.
if python3.found() and 'mocap-clean' in client_exes and 'mocap-synth' in client_exes
  benchmark('clean-method', python3,
    args : [files('run_method.py'), '--synth', client_exes['mocap-synth'],
            '--clean', client_exes['mocap-clean']],
    timeout : 600)
endif

# Number parsing end to end (issue 16): mocap-clean and mocap-feed on the same corpus, this build
# beside $MOCAP_BENCH_BASE (another build directory) when that is set.
if python3.found() and 'mocap-clean' in client_exes and 'mocap-feed' in client_exes and 'mocap-synth' in client_exes
  benchmark('numbers', python3,
    args : [files('run_numbers.py'), 'this=' + meson.project_build_root()],
    depends : [client_exes['mocap-clean'], client_exes['mocap-feed'], client_exes['mocap-synth']],
    timeout : 900)
endif

# A corpus at once (issue 19): --jobs 2 against --jobs 1 and against GNU parallel over single runs.
if python3.found() and 'mocap-clean' in client_exes and 'mocap-synth' in client_exes
  benchmark('clean-corpus', python3,
    args : [files('run_corpus.py'), '--synth', client_exes['mocap-synth'],
            '--clean', client_exes['mocap-clean']],
    timeout : 900)
endif
