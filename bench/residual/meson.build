# bench/residual/: mocap-clean --suggest-cutoffs (2 and 1 threads) against the numpy reference.
if python3.found() and 'mocap-clean' in client_exes and 'mocap-synth' in client_exes and 'mocap-convert' in client_exes
  benchmark('residual', python3,
    args : [files('run_residual.py'), '--synth', client_exes['mocap-synth'],
            '--clean', client_exes['mocap-clean'], '--convert', client_exes['mocap-convert'],
            '--reference', files('../../tests/residual/ref_residual.py')],
    timeout : 1200)
endif
