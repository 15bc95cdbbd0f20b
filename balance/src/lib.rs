//! Humanoid balance control on qp-dual (work in progress).
