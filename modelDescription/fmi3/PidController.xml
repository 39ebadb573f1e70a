<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="PidController" instantiationToken="{e68ff71d-9925-063e-aa2e-8664ca0f47df}" description="PID controller: actuation = kp e + ki integral(e) + kd de/dt (filtered), e = setpoint - measurement, clamped, with anti-windup" generationTool="beamfmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="PidController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="true" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="true" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="initialization, termination, reset, FMU states, parameter changes"/>
    <Category name="logSingularLinearSystems" description="singular linear systems in the solver"/>
    <Category name="logNonlinearSystems" description="Newton iterations of the solver"/>
    <Category name="logDynamicStateSelection" description="dynamic state selection (not used by this FMU)"/>
    <Category name="logStatusWarning" description="calls that return fmi3Warning"/>
    <Category name="logStatusDiscard" description="calls that return fmi3Discard (steps that could not be computed)"/>
    <Category name="logStatusError" description="calls that return fmi3Error (always logged)"/>
    <Category name="logStatusFatal" description="calls that return fmi3Fatal (always logged)"/>
    <Category name="logStatusPending" description="asynchronous steps (not used: steps are synchronous)"/>
    <Category name="logAll" description="all categories"/>
    <Category name="logCalls" description="every FMI function call with its arguments"/>
    <Category name="logSolver" description="communication steps: sub-steps and the time they took"/>
    <Category name="logStatistics" description="at fmi3Terminate: steps, Newton iterations, residuals, Jacobians, factorisations, solves and where the time went"/>
  </LogCategories>
  <DefaultExperiment startTime="0"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="simulation time" causality="independent" variability="continuous" unit="s"/>
    <!--FMI 2.0 index 1 -->
    <Float64 name="measurement" valueReference="1" description="measured value of the controlled quantity" causality="input" variability="continuous" unit="m/s" start="0"/>
    <!--FMI 2.0 index 2 -->
    <Float64 name="setpoint" valueReference="2" description="setpoint of the controlled quantity; error = setpoint - measurement" causality="input" variability="continuous" unit="m/s" start="0"/>
    <!--FMI 2.0 index 3 -->
    <Float64 name="actuation" valueReference="3" description="actuation: PID law of the error, clamped to [actuation_min, actuation_max]" causality="output" variability="continuous" intermediateUpdate="true" unit="N"/>
    <!--FMI 2.0 index 4 -->
    <Float64 name="controller.kp" valueReference="4" description="proportional gain kp: actuation per unit error" causality="parameter" variability="fixed" start="300"/>
    <!--FMI 2.0 index 5 -->
    <Float64 name="controller.ki" valueReference="5" description="integral gain ki: actuation per unit error and second" causality="parameter" variability="fixed" start="0"/>
    <!--FMI 2.0 index 6 -->
    <Float64 name="controller.kd" valueReference="6" description="derivative gain kd: actuation per unit error rate" causality="parameter" variability="fixed" start="0"/>
    <!--FMI 2.0 index 7 -->
    <Float64 name="controller.derivative_filter" valueReference="7" description="time constant Tf of the derivative filter kd s/(1 + Tf s); 0: backward difference over the last step" causality="parameter" variability="fixed" unit="s" min="0" start="0"/>
    <!--FMI 2.0 index 8 -->
    <Float64 name="controller.actuation_min" valueReference="8" description="lower limit of the actuation" causality="parameter" variability="fixed" unit="N" start="-10000"/>
    <!--FMI 2.0 index 9 -->
    <Float64 name="controller.actuation_max" valueReference="9" description="upper limit of the actuation" causality="parameter" variability="fixed" unit="N" start="10000"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="1 2"/>
    <InitialUnknown valueReference="3" dependencies="1 2 4 5 6 7 8 9"/>
  </ModelStructure>
</fmiModelDescription>
