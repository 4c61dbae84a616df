//! Cached eigenvalue certificates: the built-in model's is embedded (made by
//! `waitr certify-model --write-builtin-cache`); for a URDF file it lives
//! beside the file as `<file>.eigen.json`. A certificate is used only when
//! its model digest matches; otherwise the bounds are recomputed.

use super::eigen_bound::{certify_eigen_bounds, EigenBound, EigenBoundOptions};
use crate::error::{Error, Result};
use crate::model::Model;
use std::path::Path;

pub const FORMAT: &str = "waitr-eigen-bound/1";
pub const BUILTIN_CACHE: &str = include_str!("../model/builtin/kinova_gen3_tray.eigen.json");

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct EigenCertificate {
    pub format: String,
    pub model_digest: String,
    pub bound: EigenBound,
}

/// Where the bounds came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CacheStatus {
    Builtin,
    File,
    Computed,
}

fn parse(text: &str) -> Option<EigenCertificate> {
    serde_json::from_str::<EigenCertificate>(text).ok().filter(|c| c.format == FORMAT)
}

/// Bounds for `model`, from a matching cache or computed (and then written
/// to `cache_file` if given).
///
/// # Errors
/// `Io` if the cache file cannot be written.
pub fn eigen_bounds_cached(model: &Model, cache_file: Option<&Path>, opts: &EigenBoundOptions) -> Result<(EigenBound, CacheStatus)> {
    let digest = model.digest();
    if let Some(c) = parse(BUILTIN_CACHE).filter(|c| c.model_digest == digest) {
        return Ok((c.bound, CacheStatus::Builtin));
    }
    if let Some(path) = cache_file {
        if let Some(c) = std::fs::read_to_string(path).ok().as_deref().and_then(parse).filter(|c| c.model_digest == digest) {
            return Ok((c.bound, CacheStatus::File));
        }
    }
    let bound = certify_eigen_bounds(model, opts);
    if let Some(path) = cache_file {
        let cert = EigenCertificate { format: FORMAT.into(), model_digest: digest, bound: bound.clone() };
        let text = serde_json::to_string_pretty(&cert).expect("serialisable");
        // Write to a temporary file and rename: never a half-written cache.
        let tmp = path.with_extension("eigen.json.tmp");
        std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, path)).map_err(|e| Error::new(crate::ErrorKind::Io, format!("{}: cannot write the eigenvalue certificate: {e}", path.display())))?;
    }
    Ok((bound, CacheStatus::Computed))
}
