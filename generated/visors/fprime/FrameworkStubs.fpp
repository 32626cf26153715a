# FrameworkStubs.fpp - NOT PART OF THE GENERATED MODEL: minimal stand-ins of F Prime framework
# definitions, so the generated FPP can be checked (fpp-check) and turned into a dictionary
# (fpp-to-dict) outside an F Prime project. Inside an F Prime project leave this file out: the
# framework's own Fw and config definitions (same names, same signatures) replace it.
# Written by visors-logic; the same for every spec.

# ---------------------------------------------------------------- framework type aliases (config/FpConfig.fpp)

@ The type of ids of commands, channels, events, parameters and data products
type FwIdType = U32
type FwOpcodeType = FwIdType
type FwChanIdType = FwIdType
type FwEventIdType = FwIdType
type FwPrmIdType = FwIdType
type FwDpIdType = FwIdType
type FwDpPriorityType = U32
type FwPacketDescriptorType = U16
type FwSizeType = U64
type FwSizeStoreType = U16
type FwTimeBaseStoreType = U16
type FwTimeContextStoreType = U8
type FwTlmPacketizeIdType = U16

@ The size of a fixed-length string
constant FW_FIXED_LENGTH_STRING_SIZE = 256

module Fw {

  # -------------------------------------------------------------- types

  @ Serialized command arguments (a C++ class in F Prime)
  type CmdArgBuffer

  @ A serialized parameter value (a C++ class in F Prime)
  type ParamBuffer

  @ The response to a command
  enum CmdResponse {
    OK = 0
    INVALID_OPCODE = 1
    VALIDATION_ERROR = 2
    FORMAT_ERROR = 3
    EXECUTION_ERROR = 4
    BUSY = 5
  }

  @ The validity of a parameter value
  enum ParamValid {
    UNINIT = 0
    VALID = 1
    INVALID = 2
    DEFAULT = 3
  }

  @ The state of a data product (config/DpCfg.fpp; named by every dictionary)
  enum DpState: U8 {
    UNTRANSMITTED = 0
    PARTIAL = 1
    TRANSMITTED = 2
  } default UNTRANSMITTED

  module DpCfg {

    @ The size of the user data of a data product container
    constant CONTAINER_USER_DATA_SIZE = 32

    @ Processing types of a data product
    enum ProcType: U8 {
      PROC_TYPE_ZERO = 0x01
      PROC_TYPE_ONE = 0x02
      PROC_TYPE_TWO = 0x04
    }

  }

  # -------------------------------------------------------------- ports

  @ Port for sending a command to a component
  port Cmd(
            opCode: FwOpcodeType @< Command opcode
            cmdSeq: U32 @< Command sequence number
            ref args: CmdArgBuffer @< Buffer containing the arguments
          )

  @ Port for registering a command
  port CmdReg(
               opCode: FwOpcodeType @< Command opcode
             )

  @ Port for sending a command response
  port CmdResponse(
                    opCode: FwOpcodeType @< Command opcode
                    cmdSeq: U32 @< Command sequence number
                    $response: CmdResponse @< The command response
                  )

  @ Port for getting a parameter value
  port PrmGet(
               $id: FwPrmIdType @< Parameter id
               ref val: ParamBuffer @< Buffer holding the serialized value
             ) -> ParamValid

  @ Port for setting a parameter value
  port PrmSet(
               $id: FwPrmIdType @< Parameter id
               ref val: ParamBuffer @< Buffer holding the serialized value
             )

}
