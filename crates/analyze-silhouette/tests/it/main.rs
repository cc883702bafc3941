//! Closed-form checks of the silhouette analyzer (docs/model.md §4): a regular N-gon of projected
//! radius r px deviates from its circle by r(1 − cos(π/N)); ε px needs N ≥ π / acos(1 − ε/r).

mod bad_input;
mod closed_form;
mod edges;
mod scenes;
