# systemd/: unit and default config (issue 4)
