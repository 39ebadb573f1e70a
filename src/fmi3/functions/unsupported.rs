//! The functions of fmi3Functions.h this FMU does not support (Model Exchange, Scheduled
//! Execution, event mode, clocks, configuration mode, variable dependencies, output
//! derivatives): fmi3Error with the reason logged. Safety: see the module documentation
//! of `fmi3::functions`.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer
#![allow(non_snake_case)]

use super::*;

/// Functions of fmi3Functions.h this FMU does not support: fmi3Error with the reason
/// logged (after the check that the instance is live and usable).
macro_rules! unsupported {
    ($(#[$doc:meta])* $name:ident, $why:literal $(, $arg:ident: $ty:ty)*) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// See the module documentation.
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: Fmi3Instance $(, $arg: $ty)*) -> Fmi3Status {
            with_instance(instance, Func3::Unsupported(stringify!($name)), |i| {
                i.unsupported(stringify!($name), $why)
            })
        }
    };
}

unsupported!(/// `fmi3EnterEventMode`: no event mode.
    fmi3EnterEventMode, "no event mode (hasEventMode=\"false\")");
unsupported!(/// `fmi3EnterStepMode`: no event mode, so never needed.
    fmi3EnterStepMode, "no event mode (hasEventMode=\"false\"): fmi3ExitInitializationMode already enters Step Mode");
unsupported!(/// `fmi3EnterConfigurationMode`: no structural parameters.
    fmi3EnterConfigurationMode, "no structural parameters");
unsupported!(/// `fmi3ExitConfigurationMode`: no structural parameters.
    fmi3ExitConfigurationMode, "no structural parameters");
unsupported!(/// `fmi3GetNumberOfVariableDependencies`: dependencies are in modelDescription.xml.
    fmi3GetNumberOfVariableDependencies, "providesPerElementDependencies=\"false\": the dependencies are in modelDescription.xml",
    _valueReference: Fmi3ValueReference, _nDependencies: *mut usize);
unsupported!(/// `fmi3GetVariableDependencies`: dependencies are in modelDescription.xml.
    fmi3GetVariableDependencies, "providesPerElementDependencies=\"false\": the dependencies are in modelDescription.xml",
    _dependent: Fmi3ValueReference, _elementIndicesOfDependent: *mut usize,
    _independents: *mut Fmi3ValueReference, _elementIndicesOfIndependents: *mut usize,
    _dependencyKinds: *mut i32, _nDependencies: usize);
unsupported!(/// `fmi3GetOutputDerivatives`: maxOutputDerivativeOrder is 0.
    fmi3GetOutputDerivatives, "no output derivatives (maxOutputDerivativeOrder=\"0\")",
    _valueReferences: *const Fmi3ValueReference, _nValueReferences: usize,
    _orders: *const i32, _values: *mut Fmi3Float64, _nValues: usize);
unsupported!(/// `fmi3GetIntervalDecimal`: no clocks.
    fmi3GetIntervalDecimal, "no clocks", _valueReferences: *const Fmi3ValueReference,
    _nValueReferences: usize, _intervals: *mut Fmi3Float64, _qualifiers: *mut i32);
unsupported!(/// `fmi3GetIntervalFraction`: no clocks.
    fmi3GetIntervalFraction, "no clocks", _valueReferences: *const Fmi3ValueReference,
    _nValueReferences: usize, _counters: *mut u64, _resolutions: *mut u64, _qualifiers: *mut i32);
unsupported!(/// `fmi3GetShiftDecimal`: no clocks.
    fmi3GetShiftDecimal, "no clocks", _valueReferences: *const Fmi3ValueReference,
    _nValueReferences: usize, _shifts: *mut Fmi3Float64);
unsupported!(/// `fmi3GetShiftFraction`: no clocks.
    fmi3GetShiftFraction, "no clocks", _valueReferences: *const Fmi3ValueReference,
    _nValueReferences: usize, _counters: *mut u64, _resolutions: *mut u64);
unsupported!(/// `fmi3SetIntervalDecimal`: no clocks.
    fmi3SetIntervalDecimal, "no clocks", _valueReferences: *const Fmi3ValueReference,
    _nValueReferences: usize, _intervals: *const Fmi3Float64);
unsupported!(/// `fmi3SetIntervalFraction`: no clocks.
    fmi3SetIntervalFraction, "no clocks", _valueReferences: *const Fmi3ValueReference,
    _nValueReferences: usize, _counters: *const u64, _resolutions: *const u64);
unsupported!(/// `fmi3SetShiftDecimal`: no clocks.
    fmi3SetShiftDecimal, "no clocks", _valueReferences: *const Fmi3ValueReference,
    _nValueReferences: usize, _shifts: *const Fmi3Float64);
unsupported!(/// `fmi3SetShiftFraction`: no clocks.
    fmi3SetShiftFraction, "no clocks", _valueReferences: *const Fmi3ValueReference,
    _nValueReferences: usize, _counters: *const u64, _resolutions: *const u64);
unsupported!(/// `fmi3EvaluateDiscreteStates`: no clocks.
    fmi3EvaluateDiscreteStates, "no clocked partitions");
unsupported!(/// `fmi3UpdateDiscreteStates`: no event mode.
    fmi3UpdateDiscreteStates, "no event mode (hasEventMode=\"false\")",
    _discreteStatesNeedUpdate: *mut Fmi3Boolean, _terminateSimulation: *mut Fmi3Boolean,
    _nominalsOfContinuousStatesChanged: *mut Fmi3Boolean,
    _valuesOfContinuousStatesChanged: *mut Fmi3Boolean, _nextEventTimeDefined: *mut Fmi3Boolean,
    _nextEventTime: *mut Fmi3Float64);
unsupported!(/// `fmi3EnterContinuousTimeMode`: Model Exchange only.
    fmi3EnterContinuousTimeMode, "Model Exchange only; this FMU is Co-Simulation");
unsupported!(/// `fmi3CompletedIntegratorStep`: Model Exchange only.
    fmi3CompletedIntegratorStep, "Model Exchange only; this FMU is Co-Simulation",
    _noSetFMUStatePriorToCurrentPoint: Fmi3Boolean, _enterEventMode: *mut Fmi3Boolean,
    _terminateSimulation: *mut Fmi3Boolean);
unsupported!(/// `fmi3SetTime`: Model Exchange only.
    fmi3SetTime, "Model Exchange only; this FMU is Co-Simulation", _time: Fmi3Float64);
unsupported!(/// `fmi3SetContinuousStates`: Model Exchange only.
    fmi3SetContinuousStates, "Model Exchange only; this FMU is Co-Simulation",
    _continuousStates: *const Fmi3Float64, _nContinuousStates: usize);
unsupported!(/// `fmi3GetContinuousStateDerivatives`: Model Exchange only.
    fmi3GetContinuousStateDerivatives, "Model Exchange only; this FMU is Co-Simulation",
    _derivatives: *mut Fmi3Float64, _nContinuousStates: usize);
unsupported!(/// `fmi3GetEventIndicators`: Model Exchange only.
    fmi3GetEventIndicators, "Model Exchange only; this FMU is Co-Simulation",
    _eventIndicators: *mut Fmi3Float64, _nEventIndicators: usize);
unsupported!(/// `fmi3GetContinuousStates`: Model Exchange only.
    fmi3GetContinuousStates, "Model Exchange only; this FMU is Co-Simulation",
    _continuousStates: *mut Fmi3Float64, _nContinuousStates: usize);
unsupported!(/// `fmi3GetNominalsOfContinuousStates`: Model Exchange only.
    fmi3GetNominalsOfContinuousStates, "Model Exchange only; this FMU is Co-Simulation",
    _nominals: *mut Fmi3Float64, _nContinuousStates: usize);
unsupported!(/// `fmi3GetNumberOfEventIndicators`: Model Exchange only.
    fmi3GetNumberOfEventIndicators, "Model Exchange only; this FMU is Co-Simulation",
    _nEventIndicators: *mut usize);
unsupported!(/// `fmi3GetNumberOfContinuousStates`: Model Exchange only.
    fmi3GetNumberOfContinuousStates, "Model Exchange only; this FMU is Co-Simulation",
    _nContinuousStates: *mut usize);
unsupported!(/// `fmi3ActivateModelPartition`: Scheduled Execution only.
    fmi3ActivateModelPartition, "Scheduled Execution only; this FMU is Co-Simulation",
    _clockReference: Fmi3ValueReference, _activationTime: Fmi3Float64);
