//! YADE 2023.02a: script generation, running the Debian binary headless, output parsing.
