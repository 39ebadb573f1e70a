<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Rotor" instantiationToken="{7a59a4a4-a0f8-34a0-4d2b-15140ed024e1}" description="Jeffcott rotor: flexible shaft, mid-span disk, driven and free revolute joints on bearings (Wang 2015, example 3)" generationTool="beamfmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Rotor" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="true" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="true" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="MPa" factor="1e-6"/>
      <DisplayUnit name="GPa" factor="1e-9"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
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
  <DefaultExperiment startTime="0" stepSize="0.0001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="simulation time" causality="independent" variability="continuous" unit="s"/>
    <!--FMI 2.0 index 1 to 3 -->
    <Float64 name="disk.F" valueReference="1" description="disk: point force along i1 to i3 (inertial frame, dead load)" causality="input" variability="continuous" unit="N" start="0 0 100">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 4 to 6 -->
    <Float64 name="disk.M" valueReference="4" description="disk: point moment about i1 to i3 (inertial frame, dead load)" causality="input" variability="continuous" unit="N.m" start="0 0 0">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 7 to 9 -->
    <Float64 name="disk.u" valueReference="7" description="disk: displacement of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m" displayUnit="mm">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 10 to 12 -->
    <Float64 name="disk.theta" valueReference="10" description="disk: rotation vector of the section, undeformed to deformed, unwrapped in time, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="rad" displayUnit="deg">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 13 to 16 -->
    <Float64 name="disk.q" valueReference="13" description="disk: unit quaternion of the deformed section frame: components 1 to 4 (1: scalar part, 2 to 4: vector part)" causality="output" variability="continuous" intermediateUpdate="true" unit="1">
      <Dimension start="4"/>
    </Float64>
    <!--FMI 2.0 index 17 to 19 -->
    <Float64 name="disk.x" valueReference="17" description="disk: position of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m" displayUnit="mm">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 20 to 22 -->
    <Float64 name="disk.v" valueReference="20" description="disk: velocity of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m/s">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 23 to 25 -->
    <Float64 name="disk.omega" valueReference="23" description="disk: angular velocity of the section, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="rad/s" displayUnit="deg/s">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 26 to 28 -->
    <Float64 name="disk.a" valueReference="26" description="disk: acceleration of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m/s2">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 29 to 31 -->
    <Float64 name="left_joint.u" valueReference="29" description="left_joint: displacement of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m" displayUnit="mm">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 32 to 34 -->
    <Float64 name="left_joint.theta" valueReference="32" description="left_joint: rotation vector of the section, undeformed to deformed, unwrapped in time, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="rad" displayUnit="deg">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 35 to 38 -->
    <Float64 name="left_joint.q" valueReference="35" description="left_joint: unit quaternion of the deformed section frame: components 1 to 4 (1: scalar part, 2 to 4: vector part)" causality="output" variability="continuous" intermediateUpdate="true" unit="1">
      <Dimension start="4"/>
    </Float64>
    <!--FMI 2.0 index 39 to 41 -->
    <Float64 name="left_joint.x" valueReference="39" description="left_joint: position of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m" displayUnit="mm">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 42 to 44 -->
    <Float64 name="left_joint.v" valueReference="42" description="left_joint: velocity of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m/s">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 45 to 47 -->
    <Float64 name="left_joint.omega" valueReference="45" description="left_joint: angular velocity of the section, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="rad/s" displayUnit="deg/s">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 48 to 50 -->
    <Float64 name="left_joint.a" valueReference="48" description="left_joint: acceleration of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m/s2">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 51 to 53 -->
    <Float64 name="right_end.u" valueReference="51" description="right_end: displacement of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m" displayUnit="mm">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 54 to 56 -->
    <Float64 name="right_end.theta" valueReference="54" description="right_end: rotation vector of the section, undeformed to deformed, unwrapped in time, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="rad" displayUnit="deg">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 57 to 60 -->
    <Float64 name="right_end.q" valueReference="57" description="right_end: unit quaternion of the deformed section frame: components 1 to 4 (1: scalar part, 2 to 4: vector part)" causality="output" variability="continuous" intermediateUpdate="true" unit="1">
      <Dimension start="4"/>
    </Float64>
    <!--FMI 2.0 index 61 to 63 -->
    <Float64 name="right_end.x" valueReference="61" description="right_end: position of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m" displayUnit="mm">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 64 to 66 -->
    <Float64 name="right_end.v" valueReference="64" description="right_end: velocity of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m/s">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 67 to 69 -->
    <Float64 name="right_end.omega" valueReference="67" description="right_end: angular velocity of the section, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="rad/s" displayUnit="deg/s">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 70 to 72 -->
    <Float64 name="right_end.a" valueReference="70" description="right_end: acceleration of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m/s2">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 73 -->
    <Float64 name="steel.E" valueReference="73" description="material steel: Young&apos;s modulus; valid range (0, inf) (bounds excluded)" causality="parameter" variability="fixed" unit="Pa" displayUnit="GPa" min="0" start="210000000000"/>
    <!--FMI 2.0 index 74 -->
    <Float64 name="steel.nu" valueReference="74" description="material steel: Poisson&apos;s ratio; valid range (-1, 0.5) (bounds excluded)" causality="parameter" variability="fixed" unit="1" min="-1" max="0.5" start="0.3"/>
    <!--FMI 2.0 index 75 -->
    <Float64 name="steel.rho" valueReference="75" description="material steel: density" causality="parameter" variability="fixed" unit="kg/m3" min="0" start="7850"/>
    <!--FMI 2.0 index 76 -->
    <Float64 name="solver.dt" valueReference="76" description="internal step of the solver: DoStep(h) takes ceil(h/dt) equal sub-steps" causality="parameter" variability="fixed" unit="s" min="1e-12" start="0.0001"/>
    <!--FMI 2.0 index 77 -->
    <Float64 name="solver.tolerance" valueReference="77" description="relative tolerance of the solver&apos;s Newton iterations (tunable: used from the next step on); valid range [0.00000000000001, 1) (bounds excluded)" causality="parameter" variability="tunable" unit="1" min="1e-14" max="1" start="1e-8"/>
    <!--FMI 2.0 index 78 -->
    <Float64 name="solver.max_steps" valueReference="78" description="most internal steps one DoStep may take (a whole number): a communication step needing more is refused at once (fmi2Discard, the state kept)" causality="parameter" variability="fixed" unit="1" min="1" max="1000000000000" start="1000000"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="17" dependencies=""/>
    <Output valueReference="20" dependencies=""/>
    <Output valueReference="23" dependencies=""/>
    <Output valueReference="26" dependencies="1 4"/>
    <Output valueReference="29" dependencies=""/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="35" dependencies=""/>
    <Output valueReference="39" dependencies=""/>
    <Output valueReference="42" dependencies=""/>
    <Output valueReference="45" dependencies=""/>
    <Output valueReference="48" dependencies="1 4"/>
    <Output valueReference="51" dependencies=""/>
    <Output valueReference="54" dependencies=""/>
    <Output valueReference="57" dependencies=""/>
    <Output valueReference="61" dependencies=""/>
    <Output valueReference="64" dependencies=""/>
    <Output valueReference="67" dependencies=""/>
    <Output valueReference="70" dependencies="1 4"/>
    <InitialUnknown valueReference="7" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="10" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="13" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="17" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="20" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="23" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="26" dependencies="1 4 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="29" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="32" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="35" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="39" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="42" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="45" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="48" dependencies="1 4 73 74 75 76 77 78"/>
    <InitialUnknown valueReference="51" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="54" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="57" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="61" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="64" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="67" dependencies="73 74 75 76 77 78"/>
    <InitialUnknown valueReference="70" dependencies="1 4 73 74 75 76 77 78"/>
  </ModelStructure>
</fmiModelDescription>
