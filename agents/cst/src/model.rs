//! A segment model q (seed §5.2.1): an abstraction's σ (or the state itself) with a low-order
//! basis for segmentation and, optionally, the higher-order basis merging uses (seed §5.2.2:
//! "the same function approximator used for learning"), and a prior weight p(q).

use rand::Rng;
use skillbus_learn::AbstractionMap;
use skillbus_wire::msg::FourierSpec;

use crate::basis::SegmentBasis;
use crate::error::CstError;

/// One candidate model for a segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    name: String,
    map: Option<AbstractionMap>,
    segment: SegmentBasis,
    merge: Option<SegmentBasis>,
    prior: f64,
}

impl Model {
    /// An abstraction as a model: segmentation over a Fourier basis of `segment_order` (the
    /// abstraction's kind and bounds), merge statistics over the abstraction's own basis.
    ///
    /// # Errors
    /// As [`skillbus_learn::FourierBasis::new`] for either basis.
    pub fn from_abstraction(map: AbstractionMap, segment_order: u32) -> Result<Model, CstError> {
        let spec = FourierSpec {
            order: segment_order,
            kind: map.fourier().kind,
        };
        let segment = SegmentBasis::fourier(spec, map.bounds().to_vec())?;
        let merge = SegmentBasis::Fourier(map.basis()?);
        Ok(Model {
            name: map.name().to_owned(),
            map: Some(map),
            segment,
            merge: Some(merge),
            prior: 1.0,
        })
    }

    /// A model over the state itself (σ = identity): the state is the basis's input. For
    /// regression data, seed Fig. 5.1.
    pub fn on_state(name: impl Into<String>, segment: SegmentBasis) -> Model {
        Model {
            name: name.into(),
            map: None,
            segment,
            merge: None,
            prior: 1.0,
        }
    }

    /// A model over an abstraction's σ with any segmentation basis.
    ///
    /// # Errors
    /// The basis does not take σ's features as inputs.
    pub fn on_abstraction(map: AbstractionMap, segment: SegmentBasis) -> Result<Model, CstError> {
        let model = Model {
            name: map.name().to_owned(),
            map: Some(map),
            segment,
            merge: None,
            prior: 1.0,
        };
        model.check_inputs(&model.segment, "segmentation")?;
        Ok(model)
    }

    /// Keeps a second set of statistics over `basis` for merging.
    ///
    /// # Errors
    /// The basis does not take the model's inputs.
    pub fn with_merge_basis(mut self, basis: SegmentBasis) -> Result<Model, CstError> {
        self.check_inputs(&basis, "merge")?;
        self.merge = Some(basis);
        Ok(self)
    }

    /// No merge statistics (segmentation only, the cheapest).
    pub fn without_merge_basis(mut self) -> Model {
        self.merge = None;
        self
    }

    /// Prior weight p(q) (normalised over the models by the segmenter; default 1).
    ///
    /// # Errors
    /// A weight that is not finite and positive.
    pub fn with_prior(mut self, weight: f64) -> Result<Model, CstError> {
        crate::error::check_positive("model prior", weight)?;
        self.prior = weight;
        Ok(self)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn abstraction(&self) -> Option<&AbstractionMap> {
        self.map.as_ref()
    }

    pub fn segment_basis(&self) -> &SegmentBasis {
        &self.segment
    }

    pub fn merge_basis(&self) -> Option<&SegmentBasis> {
        self.merge.as_ref()
    }

    pub fn prior(&self) -> f64 {
        self.prior
    }

    /// The inputs of the bases: σ's features, or the state.
    pub fn inputs(&self) -> usize {
        self.map
            .as_ref()
            .map_or(self.segment.inputs(), AbstractionMap::inputs)
    }

    /// The dimension of the full state the model reads.
    pub fn state_dim(&self) -> usize {
        self.map
            .as_ref()
            .map_or(self.segment.inputs(), AbstractionMap::state_dim)
    }

    fn check_inputs(&self, basis: &SegmentBasis, which: &str) -> Result<(), CstError> {
        if basis.inputs() == self.inputs() {
            Ok(())
        } else {
            Err(CstError::Model {
                model: self.name.clone(),
                reason: format!(
                    "{which} basis takes {} inputs, the model has {}",
                    basis.inputs(),
                    self.inputs()
                ),
            })
        }
    }

    /// φ_seg(σ(state)) and, with a merge basis, φ_merge(σ(state)). The caller checked the
    /// state's dimension and finiteness; buffers are sized here once.
    pub(crate) fn encode<R: Rng + ?Sized>(
        &self,
        state: &[f64],
        buf: &mut Encoded,
        rng: &mut R,
    ) -> Result<(), CstError> {
        match &self.map {
            None => {
                buf.sigma.clear();
                buf.sigma.extend_from_slice(state);
            }
            Some(map) => {
                buf.sigma.resize(map.inputs(), 0.0);
                map.map_into(state, &mut buf.sigma, rng)?;
            }
        }
        let input = &buf.sigma;
        buf.segment.resize(self.segment.len(), 0.0);
        self.segment
            .eval_into(input, &mut buf.segment, &mut buf.scratch);
        if let Some(merge) = &self.merge {
            buf.merge.resize(merge.len(), 0.0);
            merge.eval_into(input, &mut buf.merge, &mut buf.scratch);
        }
        Ok(())
    }
}

/// One model's features of the current state.
#[derive(Debug, Clone, Default)]
pub(crate) struct Encoded {
    /// σ(state): the model's inputs.
    pub sigma: Vec<f64>,
    pub segment: Vec<f64>,
    pub merge: Vec<f64>,
    pub scratch: Vec<f64>,
}
