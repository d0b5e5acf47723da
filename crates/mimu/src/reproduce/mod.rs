//! The paper's experiments on the simulated paper array (`mimu_sim` preset `paper`): Tables 1-5
//! and Figs 2, 5-8, each beside the paper's values and the theory ([`theory`]), with the
//! report ([`report`]) and its figures ([`figures`]); [`run`] runs them all into one folder.
pub mod experiments;
pub mod figures;
pub mod paper;
pub mod report;
pub mod run;
pub mod theory;
