//! LIGGGHTS 3.8.0: deck generation, running the Debian binary, dump parsing.
