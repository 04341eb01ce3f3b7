//! Generated models of every robot in this folder: one module per `NAME/robot.toml`, each holding
//! a unit struct that implements [`dynreg::Manipulator`]. Add a robot by adding a folder with
//! `robot.urdf` and `robot.toml`; `for_each_robot!` then lists it too.
#![no_std]

include!(concat!(env!("OUT_DIR"), "/robots.rs"));
