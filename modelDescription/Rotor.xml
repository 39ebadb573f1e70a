<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Rotor" guid="{7a59a4a4-a0f8-34a0-4d2b-15140ed024e1}" description="Jeffcott rotor: flexible shaft, mid-span disk, driven and free revolute joints on bearings (Wang 2015, example 3)" generationTool="beamfmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Rotor" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
  <DefaultExperiment startTime="0" stepSize="0.0001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="disk.F[1]" valueReference="0" description="disk: point force along i1 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="disk.F[2]" valueReference="1" description="disk: point force along i2 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="disk.F[3]" valueReference="2" description="disk: point force along i3 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N" start="100"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="disk.M[1]" valueReference="3" description="disk: point moment about i1 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="disk.M[2]" valueReference="4" description="disk: point moment about i2 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="disk.M[3]" valueReference="5" description="disk: point moment about i3 (inertial frame, dead load)" causality="input" variability="continuous">
      <Real unit="N.m" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="disk.u[1]" valueReference="6" description="disk: displacement of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="disk.u[2]" valueReference="7" description="disk: displacement of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="disk.u[3]" valueReference="8" description="disk: displacement of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="disk.theta[1]" valueReference="9" description="disk: rotation vector of the section, undeformed to deformed, unwrapped in time, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="disk.theta[2]" valueReference="10" description="disk: rotation vector of the section, undeformed to deformed, unwrapped in time, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="disk.theta[3]" valueReference="11" description="disk: rotation vector of the section, undeformed to deformed, unwrapped in time, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="disk.q[1]" valueReference="12" description="disk: unit quaternion of the deformed section frame, component 1 (scalar part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="disk.q[2]" valueReference="13" description="disk: unit quaternion of the deformed section frame, component 2 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="disk.q[3]" valueReference="14" description="disk: unit quaternion of the deformed section frame, component 3 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="disk.q[4]" valueReference="15" description="disk: unit quaternion of the deformed section frame, component 4 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="disk.x[1]" valueReference="16" description="disk: position of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="disk.x[2]" valueReference="17" description="disk: position of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="disk.x[3]" valueReference="18" description="disk: position of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="disk.v[1]" valueReference="19" description="disk: velocity of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="disk.v[2]" valueReference="20" description="disk: velocity of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="disk.v[3]" valueReference="21" description="disk: velocity of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="disk.omega[1]" valueReference="22" description="disk: angular velocity of the section, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="disk.omega[2]" valueReference="23" description="disk: angular velocity of the section, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="disk.omega[3]" valueReference="24" description="disk: angular velocity of the section, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="disk.a[1]" valueReference="25" description="disk: acceleration of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="disk.a[2]" valueReference="26" description="disk: acceleration of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="disk.a[3]" valueReference="27" description="disk: acceleration of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="left_joint.u[1]" valueReference="28" description="left_joint: displacement of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="left_joint.u[2]" valueReference="29" description="left_joint: displacement of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="left_joint.u[3]" valueReference="30" description="left_joint: displacement of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="left_joint.theta[1]" valueReference="31" description="left_joint: rotation vector of the section, undeformed to deformed, unwrapped in time, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="left_joint.theta[2]" valueReference="32" description="left_joint: rotation vector of the section, undeformed to deformed, unwrapped in time, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="left_joint.theta[3]" valueReference="33" description="left_joint: rotation vector of the section, undeformed to deformed, unwrapped in time, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="left_joint.q[1]" valueReference="34" description="left_joint: unit quaternion of the deformed section frame, component 1 (scalar part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="left_joint.q[2]" valueReference="35" description="left_joint: unit quaternion of the deformed section frame, component 2 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="left_joint.q[3]" valueReference="36" description="left_joint: unit quaternion of the deformed section frame, component 3 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="left_joint.q[4]" valueReference="37" description="left_joint: unit quaternion of the deformed section frame, component 4 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="left_joint.x[1]" valueReference="38" description="left_joint: position of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="left_joint.x[2]" valueReference="39" description="left_joint: position of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="left_joint.x[3]" valueReference="40" description="left_joint: position of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="left_joint.v[1]" valueReference="41" description="left_joint: velocity of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="left_joint.v[2]" valueReference="42" description="left_joint: velocity of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="left_joint.v[3]" valueReference="43" description="left_joint: velocity of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="left_joint.omega[1]" valueReference="44" description="left_joint: angular velocity of the section, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="left_joint.omega[2]" valueReference="45" description="left_joint: angular velocity of the section, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="left_joint.omega[3]" valueReference="46" description="left_joint: angular velocity of the section, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="left_joint.a[1]" valueReference="47" description="left_joint: acceleration of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="left_joint.a[2]" valueReference="48" description="left_joint: acceleration of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="left_joint.a[3]" valueReference="49" description="left_joint: acceleration of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="right_end.u[1]" valueReference="50" description="right_end: displacement of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="right_end.u[2]" valueReference="51" description="right_end: displacement of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="right_end.u[3]" valueReference="52" description="right_end: displacement of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="right_end.theta[1]" valueReference="53" description="right_end: rotation vector of the section, undeformed to deformed, unwrapped in time, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="right_end.theta[2]" valueReference="54" description="right_end: rotation vector of the section, undeformed to deformed, unwrapped in time, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="right_end.theta[3]" valueReference="55" description="right_end: rotation vector of the section, undeformed to deformed, unwrapped in time, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="right_end.q[1]" valueReference="56" description="right_end: unit quaternion of the deformed section frame, component 1 (scalar part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="right_end.q[2]" valueReference="57" description="right_end: unit quaternion of the deformed section frame, component 2 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="right_end.q[3]" valueReference="58" description="right_end: unit quaternion of the deformed section frame, component 3 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="right_end.q[4]" valueReference="59" description="right_end: unit quaternion of the deformed section frame, component 4 (vector part)" causality="output" variability="continuous">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="right_end.x[1]" valueReference="60" description="right_end: position of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="right_end.x[2]" valueReference="61" description="right_end: position of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="right_end.x[3]" valueReference="62" description="right_end: position of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="right_end.v[1]" valueReference="63" description="right_end: velocity of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="right_end.v[2]" valueReference="64" description="right_end: velocity of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="right_end.v[3]" valueReference="65" description="right_end: velocity of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="right_end.omega[1]" valueReference="66" description="right_end: angular velocity of the section, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="right_end.omega[2]" valueReference="67" description="right_end: angular velocity of the section, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="right_end.omega[3]" valueReference="68" description="right_end: angular velocity of the section, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="right_end.a[1]" valueReference="69" description="right_end: acceleration of the reference line, i1 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="right_end.a[2]" valueReference="70" description="right_end: acceleration of the reference line, i2 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="right_end.a[3]" valueReference="71" description="right_end: acceleration of the reference line, i3 component (inertial frame)" causality="output" variability="continuous">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="steel.E" valueReference="72" description="material steel: Young&apos;s modulus; valid range (0, inf) (bounds excluded)" causality="parameter" variability="fixed">
      <Real unit="Pa" displayUnit="GPa" min="0" start="210000000000"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="steel.nu" valueReference="73" description="material steel: Poisson&apos;s ratio; valid range (-1, 0.5) (bounds excluded)" causality="parameter" variability="fixed">
      <Real unit="1" min="-1" max="0.5" start="0.3"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="steel.rho" valueReference="74" description="material steel: density" causality="parameter" variability="fixed">
      <Real unit="kg/m3" min="0" start="7850"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="solver.dt" valueReference="75" description="internal step of the solver: DoStep(h) takes ceil(h/dt) equal sub-steps" causality="parameter" variability="fixed">
      <Real unit="s" min="1e-12" start="0.0001"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="solver.tolerance" valueReference="76" description="relative tolerance of the solver&apos;s Newton iterations (tunable: used from the next step on); valid range [0.00000000000001, 1) (bounds excluded)" causality="parameter" variability="tunable">
      <Real unit="1" min="1e-14" max="1" start="1e-8"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="solver.max_steps" valueReference="77" description="most internal steps one DoStep may take (a whole number): a communication step needing more is refused at once (fmi2Discard, the state kept)" causality="parameter" variability="fixed">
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
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies="1 2 3 4 5 6"/>
      <Unknown index="49" dependencies="1 2 3 4 5 6"/>
      <Unknown index="50" dependencies="1 2 3 4 5 6"/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies="1 2 3 4 5 6"/>
      <Unknown index="71" dependencies="1 2 3 4 5 6"/>
      <Unknown index="72" dependencies="1 2 3 4 5 6"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7" dependencies="73 74 75 76 77 78"/>
      <Unknown index="8" dependencies="73 74 75 76 77 78"/>
      <Unknown index="9" dependencies="73 74 75 76 77 78"/>
      <Unknown index="10" dependencies="73 74 75 76 77 78"/>
      <Unknown index="11" dependencies="73 74 75 76 77 78"/>
      <Unknown index="12" dependencies="73 74 75 76 77 78"/>
      <Unknown index="13" dependencies="73 74 75 76 77 78"/>
      <Unknown index="14" dependencies="73 74 75 76 77 78"/>
      <Unknown index="15" dependencies="73 74 75 76 77 78"/>
      <Unknown index="16" dependencies="73 74 75 76 77 78"/>
      <Unknown index="17" dependencies="73 74 75 76 77 78"/>
      <Unknown index="18" dependencies="73 74 75 76 77 78"/>
      <Unknown index="19" dependencies="73 74 75 76 77 78"/>
      <Unknown index="20" dependencies="73 74 75 76 77 78"/>
      <Unknown index="21" dependencies="73 74 75 76 77 78"/>
      <Unknown index="22" dependencies="73 74 75 76 77 78"/>
      <Unknown index="23" dependencies="73 74 75 76 77 78"/>
      <Unknown index="24" dependencies="73 74 75 76 77 78"/>
      <Unknown index="25" dependencies="73 74 75 76 77 78"/>
      <Unknown index="26" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
      <Unknown index="27" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
      <Unknown index="28" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
      <Unknown index="29" dependencies="73 74 75 76 77 78"/>
      <Unknown index="30" dependencies="73 74 75 76 77 78"/>
      <Unknown index="31" dependencies="73 74 75 76 77 78"/>
      <Unknown index="32" dependencies="73 74 75 76 77 78"/>
      <Unknown index="33" dependencies="73 74 75 76 77 78"/>
      <Unknown index="34" dependencies="73 74 75 76 77 78"/>
      <Unknown index="35" dependencies="73 74 75 76 77 78"/>
      <Unknown index="36" dependencies="73 74 75 76 77 78"/>
      <Unknown index="37" dependencies="73 74 75 76 77 78"/>
      <Unknown index="38" dependencies="73 74 75 76 77 78"/>
      <Unknown index="39" dependencies="73 74 75 76 77 78"/>
      <Unknown index="40" dependencies="73 74 75 76 77 78"/>
      <Unknown index="41" dependencies="73 74 75 76 77 78"/>
      <Unknown index="42" dependencies="73 74 75 76 77 78"/>
      <Unknown index="43" dependencies="73 74 75 76 77 78"/>
      <Unknown index="44" dependencies="73 74 75 76 77 78"/>
      <Unknown index="45" dependencies="73 74 75 76 77 78"/>
      <Unknown index="46" dependencies="73 74 75 76 77 78"/>
      <Unknown index="47" dependencies="73 74 75 76 77 78"/>
      <Unknown index="48" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
      <Unknown index="49" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
      <Unknown index="50" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
      <Unknown index="51" dependencies="73 74 75 76 77 78"/>
      <Unknown index="52" dependencies="73 74 75 76 77 78"/>
      <Unknown index="53" dependencies="73 74 75 76 77 78"/>
      <Unknown index="54" dependencies="73 74 75 76 77 78"/>
      <Unknown index="55" dependencies="73 74 75 76 77 78"/>
      <Unknown index="56" dependencies="73 74 75 76 77 78"/>
      <Unknown index="57" dependencies="73 74 75 76 77 78"/>
      <Unknown index="58" dependencies="73 74 75 76 77 78"/>
      <Unknown index="59" dependencies="73 74 75 76 77 78"/>
      <Unknown index="60" dependencies="73 74 75 76 77 78"/>
      <Unknown index="61" dependencies="73 74 75 76 77 78"/>
      <Unknown index="62" dependencies="73 74 75 76 77 78"/>
      <Unknown index="63" dependencies="73 74 75 76 77 78"/>
      <Unknown index="64" dependencies="73 74 75 76 77 78"/>
      <Unknown index="65" dependencies="73 74 75 76 77 78"/>
      <Unknown index="66" dependencies="73 74 75 76 77 78"/>
      <Unknown index="67" dependencies="73 74 75 76 77 78"/>
      <Unknown index="68" dependencies="73 74 75 76 77 78"/>
      <Unknown index="69" dependencies="73 74 75 76 77 78"/>
      <Unknown index="70" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
      <Unknown index="71" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
      <Unknown index="72" dependencies="1 2 3 4 5 6 73 74 75 76 77 78"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
