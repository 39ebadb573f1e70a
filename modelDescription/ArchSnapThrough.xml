<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ArchSnapThrough" guid="{9da20ff9-911b-772b-ab29-7b96621e0cc0}" description="Dynamic snap-through of a clamped-hinged circular arch under a rising crown load (Wang 2015, example 2)" generationTool="beamfmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="ArchSnapThrough" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <Category name="logStatusWarning" description="calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="calls that return fmi2Discard (steps that could not be computed)"/>
    <Category name="logStatusError" description="calls that return fmi2Error (always logged)"/>
    <Category name="logStatusFatal" description="calls that return fmi2Fatal (always logged)"/>
    <Category name="logStatusPending" description="asynchronous steps (not used: steps are synchronous)"/>
    <Category name="logAll" description="all categories"/>
    <Category name="logCalls" description="every FMI function call with its arguments"/>
    <Category name="logSolver" description="communication steps: sub-steps and the time they took"/>
    <Category name="logStatistics" description="at fmi2Terminate: steps, Newton iterations, residuals, Jacobians, factorisations, solves and where the time went"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="crown.F[1]" valueReference="0" description="crown: point force along i1 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="crown.F[2]" valueReference="1" description="crown: point force along i2 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N" start="-1000"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="crown.F[3]" valueReference="2" description="crown: point force along i3 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="crown.M[1]" valueReference="3" description="crown: point moment about i1 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="crown.M[2]" valueReference="4" description="crown: point moment about i2 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="crown.M[3]" valueReference="5" description="crown: point moment about i3 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="crown.u[1]" valueReference="6" description="crown: displacement of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="crown.u[2]" valueReference="7" description="crown: displacement of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="crown.u[3]" valueReference="8" description="crown: displacement of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="crown.theta[1]" valueReference="9" description="crown: rotation vector of the section, undeformed to deformed, unwrapped in time, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="crown.theta[2]" valueReference="10" description="crown: rotation vector of the section, undeformed to deformed, unwrapped in time, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="crown.theta[3]" valueReference="11" description="crown: rotation vector of the section, undeformed to deformed, unwrapped in time, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="crown.q[1]" valueReference="12" description="crown: unit quaternion of the deformed section frame, component 1 (scalar part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="crown.q[2]" valueReference="13" description="crown: unit quaternion of the deformed section frame, component 2 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="crown.q[3]" valueReference="14" description="crown: unit quaternion of the deformed section frame, component 3 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="crown.q[4]" valueReference="15" description="crown: unit quaternion of the deformed section frame, component 4 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="crown.x[1]" valueReference="16" description="crown: position of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="crown.x[2]" valueReference="17" description="crown: position of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="crown.x[3]" valueReference="18" description="crown: position of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="crown.v[1]" valueReference="19" description="crown: velocity of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="crown.v[2]" valueReference="20" description="crown: velocity of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="crown.v[3]" valueReference="21" description="crown: velocity of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="crown.omega[1]" valueReference="22" description="crown: angular velocity of the section, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="crown.omega[2]" valueReference="23" description="crown: angular velocity of the section, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="crown.omega[3]" valueReference="24" description="crown: angular velocity of the section, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="crown.a[1]" valueReference="25" description="crown: acceleration of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="crown.a[2]" valueReference="26" description="crown: acceleration of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="crown.a[3]" valueReference="27" description="crown: acceleration of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="clamp.F[1]" valueReference="28" description="clamp: support reaction force, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="clamp.F[2]" valueReference="29" description="clamp: support reaction force, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="clamp.F[3]" valueReference="30" description="clamp: support reaction force, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="clamp.M[1]" valueReference="31" description="clamp: support reaction moment, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="clamp.M[2]" valueReference="32" description="clamp: support reaction moment, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="clamp.M[3]" valueReference="33" description="clamp: support reaction moment, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="hinge.F[1]" valueReference="34" description="hinge: support reaction force, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="hinge.F[2]" valueReference="35" description="hinge: support reaction force, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="hinge.F[3]" valueReference="36" description="hinge: support reaction force, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="hinge.M[1]" valueReference="37" description="hinge: support reaction moment, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="hinge.M[2]" valueReference="38" description="hinge: support reaction moment, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="hinge.M[3]" valueReference="39" description="hinge: support reaction moment, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="m.E" valueReference="40" description="material m: Young&apos;s modulus; valid range (0, inf) (bounds excluded)" causality="parameter" variability="fixed">
      <Real unit="Pa" displayUnit="GPa" min="0" start="3000000"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="m.nu" valueReference="41" description="material m: Poisson&apos;s ratio; valid range (-1, 0.5) (bounds excluded)" causality="parameter" variability="fixed">
      <Real unit="1" min="-1" max="0.5" start="0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="m.rho" valueReference="42" description="material m: density" causality="parameter" variability="fixed">
      <Real unit="kg/m3" min="0" start="1e-9"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="solver.dt" valueReference="43" description="internal step of the solver: DoStep(h) takes ceil(h/dt) equal sub-steps" causality="parameter" variability="fixed">
      <Real unit="s" min="1e-12" start="0.001"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="solver.tolerance" valueReference="44" description="relative tolerance of the solver&apos;s Newton iterations (tunable: used from the next step on); valid range [0.00000000000001, 1) (bounds excluded)" causality="parameter" variability="tunable">
      <Real unit="1" min="1e-14" max="1" start="0.0001"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="solver.max_steps" valueReference="45" description="most internal steps one DoStep may take (a whole number): a communication step needing more is refused at once (fmi2Discard, the state kept)" causality="parameter" variability="fixed">
      <Real unit="1" min="1" max="1000000000000" start="1000000"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies="1 2 3 4 5 6"/>
      <Unknown index="27" dependencies="1 2 3 4 5 6"/>
      <Unknown index="28" dependencies="1 2 3 4 5 6"/>
      <Unknown index="29" dependencies="1 2 3 4 5 6"/>
      <Unknown index="30" dependencies="1 2 3 4 5 6"/>
      <Unknown index="31" dependencies="1 2 3 4 5 6"/>
      <Unknown index="32" dependencies="1 2 3 4 5 6"/>
      <Unknown index="33" dependencies="1 2 3 4 5 6"/>
      <Unknown index="34" dependencies="1 2 3 4 5 6"/>
      <Unknown index="35" dependencies="1 2 3 4 5 6"/>
      <Unknown index="36" dependencies="1 2 3 4 5 6"/>
      <Unknown index="37" dependencies="1 2 3 4 5 6"/>
      <Unknown index="38" dependencies="1 2 3 4 5 6"/>
      <Unknown index="39" dependencies="1 2 3 4 5 6"/>
      <Unknown index="40" dependencies="1 2 3 4 5 6"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7" dependencies="41 42 43 44 45 46"/>
      <Unknown index="8" dependencies="41 42 43 44 45 46"/>
      <Unknown index="9" dependencies="41 42 43 44 45 46"/>
      <Unknown index="10" dependencies="41 42 43 44 45 46"/>
      <Unknown index="11" dependencies="41 42 43 44 45 46"/>
      <Unknown index="12" dependencies="41 42 43 44 45 46"/>
      <Unknown index="13" dependencies="41 42 43 44 45 46"/>
      <Unknown index="14" dependencies="41 42 43 44 45 46"/>
      <Unknown index="15" dependencies="41 42 43 44 45 46"/>
      <Unknown index="16" dependencies="41 42 43 44 45 46"/>
      <Unknown index="17" dependencies="41 42 43 44 45 46"/>
      <Unknown index="18" dependencies="41 42 43 44 45 46"/>
      <Unknown index="19" dependencies="41 42 43 44 45 46"/>
      <Unknown index="20" dependencies="41 42 43 44 45 46"/>
      <Unknown index="21" dependencies="41 42 43 44 45 46"/>
      <Unknown index="22" dependencies="41 42 43 44 45 46"/>
      <Unknown index="23" dependencies="41 42 43 44 45 46"/>
      <Unknown index="24" dependencies="41 42 43 44 45 46"/>
      <Unknown index="25" dependencies="41 42 43 44 45 46"/>
      <Unknown index="26" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="27" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="28" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="29" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="30" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="31" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="32" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="33" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="34" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="35" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="36" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="37" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="38" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="39" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
      <Unknown index="40" dependencies="1 2 3 4 5 6 41 42 43 44 45 46"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
