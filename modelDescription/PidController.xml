<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PidController" guid="{e68ff71d-9925-063e-aa2e-8664ca0f47df}" description="PID controller: actuation = kp e + ki integral(e) + kd de/dt (filtered), e = setpoint - measurement, clamped, with anti-windup" generationTool="beamfmu 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="PidController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
  <DefaultExperiment startTime="0"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="measurement" valueReference="0" description="measured value of the controlled quantity" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="setpoint" valueReference="1" description="setpoint of the controlled quantity; error = setpoint - measurement" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="actuation" valueReference="2" description="actuation: PID law of the error, clamped to [actuation_min, actuation_max]" causality="output" variability="continuous">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="controller.kp" valueReference="3" description="proportional gain kp: actuation per unit error" causality="parameter" variability="fixed">
      <Real start="300"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="controller.ki" valueReference="4" description="integral gain ki: actuation per unit error and second" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="controller.kd" valueReference="5" description="derivative gain kd: actuation per unit error rate" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="controller.derivative_filter" valueReference="6" description="time constant Tf of the derivative filter kd s/(1 + Tf s); 0: backward difference over the last step" causality="parameter" variability="fixed">
      <Real unit="s" min="0" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="controller.actuation_min" valueReference="7" description="lower limit of the actuation" causality="parameter" variability="fixed">
      <Real unit="N" start="-10000"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="controller.actuation_max" valueReference="8" description="upper limit of the actuation" causality="parameter" variability="fixed">
      <Real unit="N" start="10000"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2 4 5 6 7 8 9"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
