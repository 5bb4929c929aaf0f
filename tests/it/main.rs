//! The integration tests, one binary: each module tests one part of lfo through its public
//! library or its command line (`cargo test --test it MODULE::`).

mod articulated;
mod articulation;
mod calibrate;
mod caption_cli;
mod chain;
mod cli;
mod demo;
mod demo_frames;
mod describe_eval;
mod describe_onnx;
mod eval_split;
mod language;
mod layers;
mod manual;
mod part;
mod peers;
mod render;
mod report;
mod robots;
mod scene;
mod sim_cli;
mod sim_ik;
mod sim_inputs;
mod sim_robot;
mod sim_tasks;
mod slurm;
mod split;
mod synth;
mod track;
mod truth;
mod video_common;
