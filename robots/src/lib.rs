//! Generated models of the robots in this folder.
