// The Unity package's sample component (DeixisAvatarDriver) run outside
// Unity, on the stand-in UnityEngine of UnityStubs.cs, against libdeixis.so:
// a T-pose Humanoid rig unlike deixis's skeleton (longer arms, turned 30
// degrees, away from the origin, every bone's own axes turned at random)
// is driven by the demo session, and at every frame each mapped bone must
// point where its deixis joint points (bone -> mapped child bone against
// joint -> child joint, world directions, within 0.01 degrees), with no
// error logged and no sample refused.
//
// With "left", the user is left-handed and the avatar points with its left
// hand (every pair mirrored).
//
//   mono SampleTest.exe SESSION.csv [left]
using System;
using System.Collections.Generic;
using System.Globalization;
using System.IO;
using System.Reflection;
using UnityEngine;

static class SampleTest
{
    struct BoneSpec
    {
        public HumanBodyBones bone, parent;
        public Vector3 offset;  // T-pose, character axes, from the parent bone (the root for Hips)
        public BoneSpec(HumanBodyBones bone, HumanBodyBones parent, float x, float y, float z)
        {
            this.bone = bone; this.parent = parent; offset = new Vector3(x, y, z);
        }
    }

    const HumanBodyBones None = HumanBodyBones.LastBone;

    static readonly BoneSpec[] Rig =
    {
        new BoneSpec(HumanBodyBones.Hips, None, 0f, 1.0f, -0.02f),
        new BoneSpec(HumanBodyBones.Spine, HumanBodyBones.Hips, 0f, 0.11f, 0.01f),
        new BoneSpec(HumanBodyBones.Chest, HumanBodyBones.Spine, 0f, 0.13f, 0f),
        new BoneSpec(HumanBodyBones.UpperChest, HumanBodyBones.Chest, 0f, 0.14f, -0.01f),
        new BoneSpec(HumanBodyBones.Neck, HumanBodyBones.UpperChest, 0f, 0.16f, 0.01f),
        new BoneSpec(HumanBodyBones.Head, HumanBodyBones.Neck, 0f, 0.1f, 0.03f),
        new BoneSpec(HumanBodyBones.LeftEye, HumanBodyBones.Head, -0.032f, 0.07f, 0.09f),
        new BoneSpec(HumanBodyBones.RightEye, HumanBodyBones.Head, 0.032f, 0.07f, 0.09f),
        new BoneSpec(HumanBodyBones.RightShoulder, HumanBodyBones.UpperChest, 0.03f, 0.11f, 0f),
        new BoneSpec(HumanBodyBones.RightUpperArm, HumanBodyBones.RightShoulder, 0.16f, 0f, 0f),
        new BoneSpec(HumanBodyBones.RightLowerArm, HumanBodyBones.RightUpperArm, 0.32f, 0f, 0f),
        new BoneSpec(HumanBodyBones.RightHand, HumanBodyBones.RightLowerArm, 0.27f, 0f, 0f),
        new BoneSpec(HumanBodyBones.RightIndexProximal, HumanBodyBones.RightHand, 0.1f, 0f, 0.03f),
        new BoneSpec(HumanBodyBones.RightIndexIntermediate, HumanBodyBones.RightIndexProximal, 0.045f, 0f, 0f),
        new BoneSpec(HumanBodyBones.RightIndexDistal, HumanBodyBones.RightIndexIntermediate, 0.027f, 0f, 0f),
        new BoneSpec(HumanBodyBones.RightMiddleProximal, HumanBodyBones.RightHand, 0.1f, 0f, 0.005f),
        new BoneSpec(HumanBodyBones.LeftShoulder, HumanBodyBones.UpperChest, -0.03f, 0.11f, 0f),
        new BoneSpec(HumanBodyBones.LeftUpperArm, HumanBodyBones.LeftShoulder, -0.16f, 0f, 0f),
        new BoneSpec(HumanBodyBones.LeftLowerArm, HumanBodyBones.LeftUpperArm, -0.32f, 0f, 0f),
        new BoneSpec(HumanBodyBones.LeftHand, HumanBodyBones.LeftLowerArm, -0.27f, 0f, 0f),
        new BoneSpec(HumanBodyBones.LeftIndexProximal, HumanBodyBones.LeftHand, -0.1f, 0f, 0.03f),
        new BoneSpec(HumanBodyBones.LeftIndexIntermediate, HumanBodyBones.LeftIndexProximal, -0.045f, 0f, 0f),
        new BoneSpec(HumanBodyBones.LeftIndexDistal, HumanBodyBones.LeftIndexIntermediate, -0.027f, 0f, 0f),
        new BoneSpec(HumanBodyBones.LeftMiddleProximal, HumanBodyBones.LeftHand, -0.1f, 0f, 0.005f),
        new BoneSpec(HumanBodyBones.RightUpperLeg, HumanBodyBones.Hips, 0.09f, -0.05f, 0f),
        new BoneSpec(HumanBodyBones.LeftUpperLeg, HumanBodyBones.Hips, -0.09f, -0.05f, 0f),
    };

    // (rig bone, its mapped child bone, deixis joint, deixis child joint)
    // The pairs of a left-handed user's avatar: every name mirrored.
    static object[] Mirrored(object[] d)
    {
        Func<string, string> swap = n => n.Replace("Right", "\u0001").Replace("Left", "Right").Replace("\u0001", "Left");
        return new object[] { Enum.Parse(typeof(HumanBodyBones), swap(d[0].ToString())), Enum.Parse(typeof(HumanBodyBones), swap(d[1].ToString())),
                              swap((string)d[2]), swap((string)d[3]) };
    }

    static readonly object[][] Directions =
    {
        new object[] { HumanBodyBones.Hips, HumanBodyBones.Spine, "Hips", "Spine" },
        new object[] { HumanBodyBones.Spine, HumanBodyBones.Chest, "Spine", "Spine1" },
        new object[] { HumanBodyBones.Chest, HumanBodyBones.UpperChest, "Spine1", "Spine2" },
        new object[] { HumanBodyBones.UpperChest, HumanBodyBones.Neck, "Spine2", "Neck" },
        new object[] { HumanBodyBones.Neck, HumanBodyBones.Head, "Neck", "Head" },
        new object[] { HumanBodyBones.RightShoulder, HumanBodyBones.RightUpperArm, "RightShoulder", "RightArm" },
        new object[] { HumanBodyBones.RightUpperArm, HumanBodyBones.RightLowerArm, "RightArm", "RightForeArm" },
        new object[] { HumanBodyBones.RightLowerArm, HumanBodyBones.RightHand, "RightForeArm", "RightHand" },
        new object[] { HumanBodyBones.RightHand, HumanBodyBones.RightIndexProximal, "RightHand", "RightHandIndex1" },
        new object[] { HumanBodyBones.RightIndexProximal, HumanBodyBones.RightIndexIntermediate, "RightHandIndex1", "RightHandIndex2" },
        new object[] { HumanBodyBones.RightIndexIntermediate, HumanBodyBones.RightIndexDistal, "RightHandIndex2", "RightHandIndex3" },
        new object[] { HumanBodyBones.LeftShoulder, HumanBodyBones.LeftUpperArm, "LeftShoulder", "LeftArm" },
        new object[] { HumanBodyBones.LeftUpperArm, HumanBodyBones.LeftLowerArm, "LeftArm", "LeftForeArm" },
        new object[] { HumanBodyBones.LeftLowerArm, HumanBodyBones.LeftHand, "LeftForeArm", "LeftHand" },
        new object[] { HumanBodyBones.LeftHand, HumanBodyBones.LeftMiddleProximal, "LeftHand", "LeftHand_End" },
    };

    static Quaternion RandomRotation(System.Random random)
    {
        var axis = new Vector3((float)random.NextDouble() - 0.5f, (float)random.NextDouble() - 0.5f, (float)random.NextDouble() - 0.5f);
        return Quaternion.AngleAxis((float)(random.NextDouble() * 360.0), axis);
    }

    static int Main(string[] args)
    {
        if (args.Length < 1 || args.Length > 2 || (args.Length == 2 && args[1] != "left"))
        {
            Console.Error.WriteLine("usage: mono SampleTest.exe SESSION.csv [left]");
            return 2;
        }
        bool left = args.Length == 2;
        object[][] directions = Directions;
        if (left) directions = Array.ConvertAll(Directions, Mirrored);
        // The character: its root on the avatar's floor, heading 30 degrees; bones in T-pose with random own axes.
        var random = new System.Random(7);
        var root = new Transform();
        root.localPosition = new Vector3(1.5f, 0f, -0.5f);
        root.localRotation = Quaternion.Euler(0f, 30f, 0f);
        var animator = new Animator();
        animator.ownTransform = root;
        foreach (BoneSpec b in Rig)
        {
            var t = new Transform();
            Transform parent = b.parent == None ? root : animator.bones[b.parent];
            Vector3 world = parent.position + root.rotation * b.offset;
            t.parent = parent;
            t.rotation = root.rotation * RandomRotation(random);
            t.position = world;
            animator.bones[b.bone] = t;
        }

        var head = new Transform();
        var wrist = new Transform();
        var tip = new Transform();
        var userTarget = new Transform();
        var avatarTarget = new Transform();
        var driver = new DeixisAvatarDriver();
        driver.userHead = head;
        driver.userWrist = wrist;
        driver.userIndexTip = tip;
        driver.userTarget = userTarget;
        driver.avatarTarget = avatarTarget;
        driver.avatarAnimator = animator;
        if (left) driver.userHand = Deixis.Hand.Left;
        const BindingFlags hidden = BindingFlags.Instance | BindingFlags.NonPublic;
        MethodInfo start = typeof(DeixisAvatarDriver).GetMethod("Start", hidden);
        MethodInfo lateUpdate = typeof(DeixisAvatarDriver).GetMethod("LateUpdate", hidden);
        start.Invoke(driver, null);
        if (!driver.enabled || driver.DeixisAvatar == null || UnityEngine.Debug.errors != 0)
        {
            Console.Error.WriteLine("SampleTest: the driver did not start");
            return 1;
        }
        Deixis.Avatar avatar = driver.DeixisAvatar;
        var joint = new Dictionary<string, int>();
        for (int j = 0; j < avatar.JointCount; ++j) joint[avatar.JointName(j)] = j;
        var positions = new float[3 * avatar.JointCount];
        var effectors = new Deixis.Effectors();

        string[] lines = File.ReadAllLines(args[0]);
        var col = new Dictionary<string, int>();
        string[] names = lines[0].Split(',');
        for (int c = 0; c < names.Length; ++c) col[names[c]] = c;
        double worst = 0.0;
        string worstWhere = "";
        int frames = 0, checkedDirections = 0;
        for (int i = 1; i < lines.Length; ++i)
        {
            if (lines[i].Length == 0) continue;
            string[] f = lines[i].Split(',');
            Func<string, float> v = n => float.Parse(f[col[n]], NumberStyles.Float, CultureInfo.InvariantCulture);
            Func<string, Vector3> p = n => new Vector3(v(n + "x"), v(n + "y"), v(n + "z"));
            Func<string, Quaternion> q = n =>
            {
                var r = new Quaternion(v(n + "qx"), v(n + "qy"), v(n + "qz"), v(n + "qw"));
                float len = (float)Math.Sqrt(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w);
                return new Quaternion(r.x / len, r.y / len, r.z / len, r.w / len);
            };
            head.position = p("head_p");
            head.rotation = q("head_");
            wrist.position = p("hand_p");
            wrist.rotation = q("hand_");
            tip.position = p("tip_p");
            userTarget.position = p("user_target_");
            avatarTarget.position = p("avatar_target_");
            UnityEngine.Time.unscaledTimeAsDouble = double.Parse(f[col["time"]], NumberStyles.Float, CultureInfo.InvariantCulture);
            lateUpdate.Invoke(driver, null);

            if (!avatar.PoseAt(UnityEngine.Time.unscaledTimeAsDouble - driver.displayDelayS, ref effectors, null, null, positions)) continue;
            ++frames;
            foreach (object[] d in directions)
            {
                Vector3 rig = animator.bones[(HumanBodyBones)d[1]].position - animator.bones[(HumanBodyBones)d[0]].position;
                int a = joint[(string)d[2]], b = joint[(string)d[3]];
                var deixis = new Vector3(positions[3 * b] - positions[3 * a], positions[3 * b + 1] - positions[3 * a + 1],
                                         positions[3 * b + 2] - positions[3 * a + 2]);
                double angle = Vector3.AngleDegrees(rig, deixis);
                ++checkedDirections;
                if (!(angle <= worst)) { worst = angle; worstWhere = "row " + i + ", " + d[0] + " vs " + d[2]; }
            }
        }
        Console.WriteLine("SampleTest (" + (left ? "left" : "right") + "-handed): " + frames + " frames, " + checkedDirections + " bone directions; worst " +
                          worst.ToString("F4", CultureInfo.InvariantCulture) + " degrees (" + worstWhere + "), " +
                          driver.RefusedSamples + " samples refused, " + UnityEngine.Debug.errors + " errors");
        bool ok = frames > 500 && worst <= 0.01 && driver.RefusedSamples == 0 && UnityEngine.Debug.errors == 0;
        typeof(DeixisAvatarDriver).GetMethod("OnDestroy", hidden).Invoke(driver, null);
        return ok ? 0 : 1;
    }
}
