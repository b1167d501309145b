# daemon/: mocapd (issue 4)
