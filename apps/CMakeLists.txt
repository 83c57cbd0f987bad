# The vantage command-line tool.
