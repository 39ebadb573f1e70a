<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="IBeamCantilever" instantiationToken="{513131d3-59dc-4c74-634c-73838288d043}" description="Steel cantilever of IPE 200 section (Gmsh mesh) under a sudden 10 kN tip load" generationTool="beamfmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="IBeamCantilever" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="true" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="true" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Float64 name="tip.F" valueReference="1" description="tip: point force along i1 to i3 (inertial frame, dead load)" causality="input" variability="continuous" unit="N" start="0 0 10000">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 4 to 6 -->
    <Float64 name="tip.M" valueReference="4" description="tip: point moment about i1 to i3 (inertial frame, dead load)" causality="input" variability="continuous" unit="N.m" start="0 0 0">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 7 to 9 -->
    <Float64 name="tip.u" valueReference="7" description="tip: displacement of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m" displayUnit="mm">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 10 to 12 -->
    <Float64 name="tip.theta" valueReference="10" description="tip: rotation vector of the section, undeformed to deformed, unwrapped in time, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="rad" displayUnit="deg">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 13 to 16 -->
    <Float64 name="tip.q" valueReference="13" description="tip: unit quaternion of the deformed section frame: components 1 to 4 (1: scalar part, 2 to 4: vector part)" causality="output" variability="continuous" intermediateUpdate="true" unit="1">
      <Dimension start="4"/>
    </Float64>
    <!--FMI 2.0 index 17 to 19 -->
    <Float64 name="tip.x" valueReference="17" description="tip: position of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m" displayUnit="mm">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 20 to 22 -->
    <Float64 name="tip.v" valueReference="20" description="tip: velocity of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m/s">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 23 to 25 -->
    <Float64 name="tip.omega" valueReference="23" description="tip: angular velocity of the section, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="rad/s" displayUnit="deg/s">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 26 to 28 -->
    <Float64 name="tip.a" valueReference="26" description="tip: acceleration of the reference line, i1 to i3 components (inertial frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="m/s2">
      <Dimension start="3"/>
    </Float64>
    <!--FMI 2.0 index 29 -->
    <Float64 name="root_flange.eps11" valueReference="29" description="root_flange: normal strain eps11 (3D, deformed section frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="1"/>
    <!--FMI 2.0 index 30 -->
    <Float64 name="root_flange.eps22" valueReference="30" description="root_flange: normal strain eps22 (3D, deformed section frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="1"/>
    <!--FMI 2.0 index 31 -->
    <Float64 name="root_flange.eps33" valueReference="31" description="root_flange: normal strain eps33 (3D, deformed section frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="1"/>
    <!--FMI 2.0 index 32 -->
    <Float64 name="root_flange.gamma23" valueReference="32" description="root_flange: engineering shear strain gamma23 (3D, deformed section frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="1"/>
    <!--FMI 2.0 index 33 -->
    <Float64 name="root_flange.gamma13" valueReference="33" description="root_flange: engineering shear strain gamma13 (3D, deformed section frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="1"/>
    <!--FMI 2.0 index 34 -->
    <Float64 name="root_flange.gamma12" valueReference="34" description="root_flange: engineering shear strain gamma12 (3D, deformed section frame)" causality="output" variability="continuous" intermediateUpdate="true" unit="1"/>
    <!--FMI 2.0 index 35 -->
    <Float64 name="steel.E" valueReference="35" description="material steel: Young&apos;s modulus; valid range (0, inf) (bounds excluded)" causality="parameter" variability="fixed" unit="Pa" displayUnit="GPa" min="0" start="210000000000"/>
    <!--FMI 2.0 index 36 -->
    <Float64 name="steel.nu" valueReference="36" description="material steel: Poisson&apos;s ratio; valid range (-1, 0.5) (bounds excluded)" causality="parameter" variability="fixed" unit="1" min="-1" max="0.5" start="0.3"/>
    <!--FMI 2.0 index 37 -->
    <Float64 name="steel.rho" valueReference="37" description="material steel: density" causality="parameter" variability="fixed" unit="kg/m3" min="0" start="7850"/>
    <!--FMI 2.0 index 38 -->
    <Float64 name="solver.dt" valueReference="38" description="internal step of the solver: DoStep(h) takes ceil(h/dt) equal sub-steps" causality="parameter" variability="fixed" unit="s" min="1e-12" start="0.0001"/>
    <!--FMI 2.0 index 39 -->
    <Float64 name="solver.tolerance" valueReference="39" description="relative tolerance of the solver&apos;s Newton iterations (tunable: used from the next step on); valid range [0.00000000000001, 1) (bounds excluded)" causality="parameter" variability="tunable" unit="1" min="1e-14" max="1" start="1e-8"/>
    <!--FMI 2.0 index 40 -->
    <Float64 name="solver.max_steps" valueReference="40" description="most internal steps one DoStep may take (a whole number): a communication step needing more is refused at once (fmi2Discard, the state kept)" causality="parameter" variability="fixed" unit="1" min="1" max="1000000000000" start="1000000"/>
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
    <Output valueReference="30" dependencies=""/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="33" dependencies=""/>
    <Output valueReference="34" dependencies=""/>
    <InitialUnknown valueReference="7" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="10" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="13" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="17" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="20" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="23" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="26" dependencies="1 4 35 36 37 38 39 40"/>
    <InitialUnknown valueReference="29" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="30" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="31" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="32" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="33" dependencies="35 36 37 38 39 40"/>
    <InitialUnknown valueReference="34" dependencies="35 36 37 38 39 40"/>
  </ModelStructure>
</fmiModelDescription>
